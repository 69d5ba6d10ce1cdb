# tools/report: `camrl reproduce` (the paper's tables and figures through the real system).
add_library(camrl_report catalog.cc runner.cc report.cc figures.cc kfold.cc)
target_link_libraries(camrl_report PUBLIC camrl_status camrl_proto_config
  PRIVATE camrl_config camrl_data camrl_progress camrl_run_cli camrl_plot nlohmann_json::nlohmann_json)

add_library(camrl_report_cli reproduce_command.cc kfold_command.cc)
target_link_libraries(camrl_report_cli PUBLIC camrl_cli_base PRIVATE camrl_report camrl_config camrl_data camrl_run_cli camrl_nn)

camrl_add_test(report_test SOURCES report_test.cc
               LIBS camrl_report camrl_config nlohmann_json::nlohmann_json LABELS report)
camrl_add_test(kfold_test SOURCES kfold_test.cc
               LIBS camrl_report camrl_config nlohmann_json::nlohmann_json LABELS report)

# camrl kfold end to end on a tiny synthetic config (DDS domains 228-229).
camrl_add_test(kfold_run_test SOURCES kfold_run_test.cc LIBS Threads::Threads LABELS multiprocess)
if(CAMRL_BUILD_TESTS)
  target_compile_definitions(kfold_run_test PRIVATE CAMRL_TEST_BIN="${CMAKE_BINARY_DIR}/bin/camrl"
    CAMRL_TEST_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  add_dependencies(kfold_run_test camrl)
  target_include_directories(kfold_run_test PRIVATE ${CMAKE_SOURCE_DIR})  # command_test_fixture.h
endif()

# End to end through bin/camrl (replay, learner and actor processes; DDS domain 196).
camrl_add_test(reproduce_test SOURCES reproduce_test.cc LIBS Threads::Threads LABELS multiprocess)
if(CAMRL_BUILD_TESTS)
  target_compile_definitions(reproduce_test PRIVATE CAMRL_TEST_BIN="${CMAKE_BINARY_DIR}/bin/camrl"
    CAMRL_TEST_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  add_dependencies(reproduce_test camrl)
  target_include_directories(reproduce_test PRIVATE ${CMAKE_SOURCE_DIR})  # command_test_fixture.h
endif()
