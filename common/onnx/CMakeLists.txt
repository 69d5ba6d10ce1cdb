# common/onnx: exported agents as ONNX models. camrl_onnx_model builds and reads model files
# (the only user of the idl/onnx.proto subset); camrl_onnx_agent runs one with OpenCV's DNN
# module (the only user of opencv_dnn).
add_library(camrl_onnx_model onnx_model.cc)
target_link_libraries(camrl_onnx_model PUBLIC camrl_status camrl_env PRIVATE camrl_atomic_file camrl_proto_onnx)

add_library(camrl_onnx_agent onnx_agent.cc)
target_link_libraries(camrl_onnx_agent PUBLIC camrl_onnx_model camrl_env PRIVATE camrl_opencv_dnn)

camrl_add_test(onnx_model_test SOURCES onnx_model_test.cc
               LIBS camrl_onnx_agent camrl_onnx_model camrl_env LABELS onnx)
