# idl/: protobuf messages (checkpoints, configs) and DDS types (compiled by idlc).

# ---- BEGIN transport/config block (owner: DDS transport + configuration) ----
# DDS wire types, compiled to C by idlc. Only camrl_transport may link camrl_idl_dds.
idlc_generate(TARGET camrl_idl_dds FILES ${CMAKE_CURRENT_SOURCE_DIR}/camrl.idl
              DEFAULT_EXTENSIBILITY final)

# The experiment configuration message: generates ${CMAKE_BINARY_DIR}/idl/config.pb.{h,cc},
# included as "idl/config.pb.h".
add_library(camrl_proto_config)
protobuf_generate(TARGET camrl_proto_config
                  PROTOS ${CMAKE_CURRENT_SOURCE_DIR}/config.proto
                  IMPORT_DIRS ${CMAKE_CURRENT_SOURCE_DIR}
                  PROTOC_OUT_DIR ${CMAKE_BINARY_DIR}/idl)
target_include_directories(camrl_proto_config PUBLIC ${CMAKE_BINARY_DIR})
target_link_libraries(camrl_proto_config PUBLIC protobuf::libprotobuf)
# ---- END transport/config block ----

# ---- BEGIN NN checkpoint block (owner: NN engine, common/nn) ----
# Checkpoints and weight payloads: ${CMAKE_BINARY_DIR}/idl/checkpoint.pb.{h,cc}, included
# as "idl/checkpoint.pb.h". Only camrl_checkpoint links it.
add_library(camrl_proto_checkpoint)
protobuf_generate(TARGET camrl_proto_checkpoint
                  PROTOS ${CMAKE_CURRENT_SOURCE_DIR}/checkpoint.proto
                  IMPORT_DIRS ${CMAKE_CURRENT_SOURCE_DIR}
                  PROTOC_OUT_DIR ${CMAKE_BINARY_DIR}/idl)
target_include_directories(camrl_proto_checkpoint PUBLIC ${CMAKE_BINARY_DIR})
target_link_libraries(camrl_proto_checkpoint PUBLIC protobuf::libprotobuf)
# ---- END NN checkpoint block ----

# ---- BEGIN TensorBoard event block (owner: common/tb) ----
# TensorBoard events: ${CMAKE_BINARY_DIR}/idl/tb_event.pb.{h,cc}, included as
# "idl/tb_event.pb.h". Only camrl_tb links it.
add_library(camrl_proto_tb_event)
protobuf_generate(TARGET camrl_proto_tb_event
                  PROTOS ${CMAKE_CURRENT_SOURCE_DIR}/tb_event.proto
                  IMPORT_DIRS ${CMAKE_CURRENT_SOURCE_DIR}
                  PROTOC_OUT_DIR ${CMAKE_BINARY_DIR}/idl)
target_include_directories(camrl_proto_tb_event PUBLIC ${CMAKE_BINARY_DIR})
target_link_libraries(camrl_proto_tb_event PUBLIC protobuf::libprotobuf)
# ---- END TensorBoard event block ----
