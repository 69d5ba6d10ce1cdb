# common/transport: the ONLY code that includes DDS headers or idlc-generated code.
# (implementation in progress; the client API headers are in place)
add_library(camrl_transport_cli bench_transport_command.cc)
target_link_libraries(camrl_transport_cli PUBLIC camrl_cli_base)
