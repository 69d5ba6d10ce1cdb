# tools/monitor: `camrl monitor`, a live terminal view of a running experiment.
# camrl_monitor: the view model and text/JSON formatting (DDS-free, tested with made-up
# stats); camrl_monitor_cli: the command (DDS through common/transport, terminal modes).
add_library(camrl_monitor monitor_model.cc)
target_link_libraries(camrl_monitor PUBLIC camrl_messages PRIVATE camrl_progress nlohmann_json::nlohmann_json)

add_library(camrl_monitor_cli monitor_command.cc monitor_terminal.cc)
target_link_libraries(camrl_monitor_cli PUBLIC camrl_cli_base
  PRIVATE camrl_monitor camrl_cli_experiment camrl_config camrl_transport camrl_services_log)

camrl_add_test(monitor_model_test SOURCES monitor_model_test.cc
               LIBS camrl_monitor nlohmann_json::nlohmann_json LABELS monitor)

# Real processes: a tiny `camrl run` on DDS domain 208, nothing on domain 209.
camrl_add_test(monitor_run_test SOURCES monitor_run_test.cc
               LIBS camrl_test_harness nlohmann_json::nlohmann_json LABELS multiprocess)
if(CAMRL_BUILD_TESTS)
  add_dependencies(monitor_run_test camrl)
endif()
