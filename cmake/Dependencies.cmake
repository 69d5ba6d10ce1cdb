# Every third-party dependency is found here, once; targets link what they need.
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Protobuf REQUIRED)
find_package(CycloneDDS REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(Threads REQUIRED)
if(CAMRL_BUILD_TESTS)
  find_package(GTest REQUIRED)
endif()

# Debian ships OpenCV's CMake package only with the full libopencv-dev; we install the
# four module packages we use and locate them directly.
find_path(OpenCV_INCLUDE_DIR opencv2/core.hpp PATH_SUFFIXES opencv4 REQUIRED)
add_library(camrl_opencv INTERFACE)
target_include_directories(camrl_opencv SYSTEM INTERFACE ${OpenCV_INCLUDE_DIR})
foreach(m core imgproc imgcodecs videoio)
  find_library(OpenCV_${m}_LIB opencv_${m} REQUIRED)
  target_link_libraries(camrl_opencv INTERFACE ${OpenCV_${m}_LIB})
endforeach()

# OpenCV's DNN module, for the ONNX agent only (common/onnx): it runs exported models with
# an inference engine camrl did not write. Kept apart from camrl_opencv so that nothing
# else links it.
find_library(OpenCV_dnn_LIB opencv_dnn REQUIRED)
add_library(camrl_opencv_dnn INTERFACE)
target_link_libraries(camrl_opencv_dnn INTERFACE camrl_opencv ${OpenCV_dnn_LIB})
