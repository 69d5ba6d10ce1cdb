# common/: libraries shared by every role. Each subfolder is one library with its own
# dependency boundary (nn: Eigen only; transport: the only DDS user; data/env: OpenCV).
add_library(camrl_status status.cc)
target_include_directories(camrl_status PUBLIC ${CMAKE_SOURCE_DIR})

# Whole-or-absent files (atomic_file.h): checkpoints and exported models.
add_library(camrl_atomic_file atomic_file.cc)
target_link_libraries(camrl_atomic_file PUBLIC camrl_status)

# This process's CPU use, published by every role in its stats (process_cpu.h).
add_library(camrl_process_cpu process_cpu.cc)
target_include_directories(camrl_process_cpu PUBLIC ${CMAKE_SOURCE_DIR})
camrl_add_test(process_cpu_test SOURCES process_cpu_test.cc LIBS camrl_process_cpu Threads::Threads LABELS unit)

# The instruction-set path of the hot kernels (cpu/cpu_isa.h), baseline code in every build.
add_library(camrl_cpu_isa cpu/cpu_isa.cc)
target_include_directories(camrl_cpu_isa PUBLIC ${CMAKE_SOURCE_DIR})
set_target_properties(camrl_cpu_isa PROPERTIES CAMRL_GENERIC_ISA ON)

add_library(camrl_cli_base cli/exit.cc)
target_link_libraries(camrl_cli_base PUBLIC camrl_status CLI11::CLI11)

# Progress with ETA for every long command (cli/progress.h); no dependency but the C library.
add_library(camrl_progress cli/progress.cc)
target_include_directories(camrl_progress PUBLIC ${CMAKE_SOURCE_DIR})
camrl_add_test(progress_test SOURCES cli/progress_test.cc LIBS camrl_progress LABELS cli)

add_subdirectory(data)
add_subdirectory(env)
add_subdirectory(nn)
add_subdirectory(onnx)
add_subdirectory(config)
add_subdirectory(transport)
add_subdirectory(tb)
add_subdirectory(render)
add_subdirectory(monitor)

# Flags and stop signals shared by the role commands (replay, learner, actor).
add_library(camrl_cli_experiment cli/experiment_flags.cc)
target_link_libraries(camrl_cli_experiment PUBLIC camrl_cli_base camrl_config PRIVATE camrl_transport)

# Every service's stats over time, written by `camrl run` and `camrl monitor --record`.
add_library(camrl_services_log cli/run_services_log.cc)
target_link_libraries(camrl_services_log PUBLIC camrl_status camrl_messages PRIVATE camrl_tb)

add_library(camrl_run_cli cli/run_command.cc cli/run_plan.cc cli/run_process.cc
  cli/run_progress.cc cli/run_orchestrator.cc cli/run_accounting.cc cli/accounting_command.cc)
target_link_libraries(camrl_run_cli PUBLIC camrl_cli_base camrl_messages camrl_proto_config
  PRIVATE camrl_config camrl_data camrl_progress camrl_transport camrl_services_log nlohmann_json::nlohmann_json)
add_subdirectory(report)  # after camrl_run_cli, which it uses
