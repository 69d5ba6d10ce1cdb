# tools/render: pictures of what an agent does. camrl_render (OpenCV drawing and video
# files on top of camrl_env: episode recording, control-sequence strips, the camera agent on
# a real video) and camrl_render_cli (`camrl render`, `camrl control`).
add_library(camrl_render episode_record.cc episode_pictures.cc image_files.cc camera_control.cc clip_suite.cc)
target_link_libraries(camrl_render PUBLIC camrl_env camrl_status camrl_opencv PRIVATE camrl_image camrl_video)

add_library(camrl_render_cli render_command.cc control_command.cc clips_command.cc)
target_link_libraries(camrl_render_cli
  PUBLIC camrl_cli_base
  PRIVATE camrl_render camrl_env camrl_data camrl_checkpoint camrl_onnx_model camrl_opencv
          camrl_agents)

camrl_add_test(render_test SOURCES episode_pictures_test.cc clip_suite_test.cc
               LIBS camrl_render camrl_env camrl_data camrl_opencv_codecs camrl_video LABELS render)
# End to end through bin/camrl of this build (tests/data holds the trained checkpoint).
camrl_add_test(render_command_test SOURCES render_command_test.cc control_command_test.cc clips_command_test.cc
               LIBS camrl_render camrl_data camrl_nn camrl_checkpoint camrl_opencv_codecs camrl_video LABELS render)
if(CAMRL_BUILD_TESTS)
  foreach(t render_test render_command_test)
    target_compile_definitions(${t} PRIVATE CAMRL_RENDER_TEST_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
      CAMRL_RENDER_TEST_BIN="${CMAKE_BINARY_DIR}/bin/camrl")
  endforeach()
  add_dependencies(render_command_test camrl)
endif()
