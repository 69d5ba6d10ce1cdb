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

# The bounded, closable hand-off between threads (queue.h); header only.
camrl_add_test(queue_test SOURCES queue_test.cc LIBS camrl_status Threads::Threads LABELS unit)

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

add_subdirectory(image)
add_subdirectory(data)
add_subdirectory(env)
add_subdirectory(nn)
add_subdirectory(onnx)
add_subdirectory(config)
add_subdirectory(messages)
add_subdirectory(transport)
add_subdirectory(tb)

# Flags and stop signals shared by the role commands (replay, learner, actor).
add_library(camrl_cli_experiment cli/experiment_flags.cc)
target_link_libraries(camrl_cli_experiment PUBLIC camrl_cli_base camrl_config PRIVATE camrl_transport)
