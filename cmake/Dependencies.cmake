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
# module packages we use and locate them directly. camrl_opencv is the core and imgproc
# modules, which every OpenCV user links. Picture files go through libjpeg and libpng
# (common/image): Debian's imgcodecs module links GDAL, OpenEXR and JPEG XL, about 185 MB
# of shared libraries, so only the tests link it (camrl_opencv_codecs), to check camrl's
# codecs against it. Video files need OpenCV's videoio module and its FFmpeg (about 280 MB
# with what it loads): CAMRL_VIDEO=OFF builds without them (the container image), and the
# commands that read or write video then say so.
find_path(OpenCV_INCLUDE_DIR opencv2/core.hpp PATH_SUFFIXES opencv4 REQUIRED)
add_library(camrl_opencv INTERFACE)
target_include_directories(camrl_opencv SYSTEM INTERFACE ${OpenCV_INCLUDE_DIR})
foreach(m core imgproc)
  find_library(OpenCV_${m}_LIB opencv_${m} REQUIRED)
  target_link_libraries(camrl_opencv INTERFACE ${OpenCV_${m}_LIB})
endforeach()
find_package(JPEG REQUIRED)
find_package(PNG REQUIRED)
if(CAMRL_BUILD_TESTS)
  find_library(OpenCV_imgcodecs_LIB opencv_imgcodecs REQUIRED)
  add_library(camrl_opencv_codecs INTERFACE)
  target_link_libraries(camrl_opencv_codecs INTERFACE camrl_opencv ${OpenCV_imgcodecs_LIB})
endif()
if(CAMRL_BUILD_TESTS AND NOT CAMRL_VIDEO)
  message(FATAL_ERROR "CAMRL_VIDEO=OFF builds bin/camrl alone (the render tests write and read "
                      "videos): configure it with -DCAMRL_BUILD_TESTS=OFF -DCAMRL_PYTHON=OFF")
endif()
add_library(camrl_video INTERFACE)
if(CAMRL_VIDEO)
  find_library(OpenCV_videoio_LIB opencv_videoio REQUIRED)
  target_link_libraries(camrl_video INTERFACE camrl_opencv ${OpenCV_videoio_LIB})
  target_compile_definitions(camrl_video INTERFACE CAMRL_VIDEO=1)
else()
  target_link_libraries(camrl_video INTERFACE camrl_opencv)
  target_compile_definitions(camrl_video INTERFACE CAMRL_VIDEO=0)
endif()

# OpenCV's DNN module, for the ONNX agent only (common/onnx): it runs exported models with
# an inference engine camrl did not write. Kept apart from camrl_opencv so that nothing
# else links it.
find_library(OpenCV_dnn_LIB opencv_dnn REQUIRED)
add_library(camrl_opencv_dnn INTERFACE)
target_link_libraries(camrl_opencv_dnn INTERFACE camrl_opencv ${OpenCV_dnn_LIB})
