# idl/: protobuf messages (checkpoints, configs, TensorBoard events) and DDS types (idlc).

# DDS wire types, compiled to C by idlc. Only camrl_transport may link camrl_idl_dds.
idlc_generate(TARGET camrl_idl_dds FILES ${CMAKE_CURRENT_SOURCE_DIR}/camrl.idl
              DEFAULT_EXTENSIBILITY final)

# camrl_proto_library(TARGET NAME.proto): a library of the generated
# ${CMAKE_BINARY_DIR}/idl/NAME.pb.{h,cc}, included as "idl/NAME.pb.h".
function(camrl_proto_library target proto)
  add_library(${target})
  protobuf_generate(TARGET ${target}
                    PROTOS ${CMAKE_CURRENT_SOURCE_DIR}/${proto}
                    IMPORT_DIRS ${CMAKE_CURRENT_SOURCE_DIR}
                    PROTOC_OUT_DIR ${CMAKE_BINARY_DIR}/idl)
  target_include_directories(${target} PUBLIC ${CMAKE_BINARY_DIR})
  target_link_libraries(${target} PUBLIC protobuf::libprotobuf)
endfunction()

camrl_proto_library(camrl_proto_config config.proto)          # experiment configuration
camrl_proto_library(camrl_proto_checkpoint checkpoint.proto)  # checkpoints, weights (camrl_checkpoint only)
camrl_proto_library(camrl_proto_tb_event tb_event.proto)      # TensorBoard events (camrl_tb only)
camrl_proto_library(camrl_proto_onnx onnx.proto)              # ONNX models (camrl_onnx_model only)
