# common/transport: the ONLY code that includes DDS headers or idlc-generated code.
# The in-process stand-in for DDS (inproc_hub.h): the roles as threads of one process.
add_library(camrl_inproc_hub inproc_hub.cc)
target_link_libraries(camrl_inproc_hub PUBLIC camrl_messages camrl_status Threads::Threads)

add_library(camrl_transport
  dds_config.cc
  dds_entity.cc
  participant.cc
  wire_convert.cc
  chunk_channel.cc
  weights_channel.cc
  sample_channel.cc
  stats_channel.cc
  control_channel.cc
  flow_channel.cc)
target_link_libraries(camrl_transport
  PUBLIC camrl_messages camrl_status Threads::Threads
  PRIVATE camrl_idl_dds CycloneDDS::ddsc camrl_process_cpu)
target_compile_definitions(camrl_transport PRIVATE CAMRL_SOURCE_DIR_AT_BUILD="${CMAKE_SOURCE_DIR}")

camrl_add_test(transport_test SOURCES transport_test.cc LIBS camrl_transport camrl_idl_dds CycloneDDS::ddsc LABELS dds)
camrl_add_test(flow_channel_test SOURCES flow_channel_test.cc LIBS camrl_transport LABELS dds)
