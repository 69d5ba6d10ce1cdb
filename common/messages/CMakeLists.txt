# common/messages: the plain structs the roles exchange (chunks, batches, weights, stats,
# control) and their validation. DDS-free: the replay core, the fuzzers and the tools use
# them without Cyclone; common/transport converts them to and from the wire.
add_library(camrl_messages messages.cc validate.cc)
target_link_libraries(camrl_messages PUBLIC camrl_status)

camrl_add_test(validate_test SOURCES validate_test.cc LIBS camrl_messages)
