# common/nn: the NN engine. camrl_nn depends on Eigen and the standard library only
# (plus camrl_status); protobuf stays in camrl_checkpoint.
# GCC 12 reports false positives inside Eigen's AVX-512 intrinsics.
add_compile_options(-Wno-maybe-uninitialized)

# The hot kernels, one unit per instruction set (kernels.h), chosen at start-up. Each unit
# gets its path's flags and its own name for Eigen; none gets -march=native.
add_library(camrl_kernels kernels.cc kernels_baseline.cc kernels_avx2.cc kernels_avx512.cc)
target_link_libraries(camrl_kernels PUBLIC camrl_cpu_isa PRIVATE Eigen3::Eigen)
set_target_properties(camrl_kernels PROPERTIES CAMRL_GENERIC_ISA ON)
set_source_files_properties(kernels_baseline.cc PROPERTIES COMPILE_DEFINITIONS "Eigen=EigenBaseline")
set_source_files_properties(kernels_avx2.cc PROPERTIES
  COMPILE_DEFINITIONS "Eigen=EigenAvx2" COMPILE_OPTIONS "-mavx2;-mfma")
set_source_files_properties(kernels_avx512.cc PROPERTIES
  COMPILE_DEFINITIONS "Eigen=EigenAvx512"
  COMPILE_OPTIONS "-mavx512f;-mavx512bw;-mavx512dq;-mavx512vl;-mfma")

add_library(camrl_nn
  tensor.cc params.cc layers.cc conv.cc trunk.cc network.cc losses.cc optimizer.cc
  learner_state.cc thread_pool.cc ddqn_learner.cc ddpg_learner.cc pose_regressor.cc augment.cc)
target_link_libraries(camrl_nn PUBLIC camrl_status camrl_kernels Eigen3::Eigen Threads::Threads)

add_library(camrl_checkpoint checkpoint/checkpoint.cc)
target_link_libraries(camrl_checkpoint PUBLIC camrl_nn PRIVATE camrl_atomic_file camrl_proto_checkpoint)

add_library(camrl_nn_cli bench_nn_command.cc)
target_link_libraries(camrl_nn_cli PUBLIC camrl_cli_base camrl_nn camrl_checkpoint PRIVATE camrl_progress)

camrl_add_test(nn_layers_test SOURCES layers_test.cc LIBS camrl_nn LABELS nn)
camrl_add_test(nn_network_test SOURCES network_test.cc LIBS camrl_nn LABELS nn)
camrl_add_test(nn_dueling_test SOURCES dueling_test.cc LIBS camrl_nn LABELS nn)
camrl_add_test(nn_augment_test SOURCES augment_test.cc LIBS camrl_nn LABELS nn)
camrl_add_test(nn_optimizer_test SOURCES optimizer_test.cc LIBS camrl_nn LABELS nn)
camrl_add_test(nn_learner_test SOURCES learner_test.cc LIBS camrl_nn LABELS nn)
camrl_add_test(nn_checkpoint_test SOURCES checkpoint/checkpoint_test.cc
               LIBS camrl_checkpoint camrl_nn LABELS nn)

# The kernels' self-check on this process's path, all of it baseline code but the kernel
# units: tests/isa_dispatch_test.cc runs it under QEMU CPU models and disassembles it.
add_library(camrl_kernels_check kernels_check.cc)
target_link_libraries(camrl_kernels_check PUBLIC camrl_kernels)
set_target_properties(camrl_kernels_check PROPERTIES CAMRL_GENERIC_ISA ON)
add_executable(camrl_kernels_selftest kernels_selftest.cc)
target_link_libraries(camrl_kernels_selftest PRIVATE camrl_kernels_check)
set_target_properties(camrl_kernels_selftest PROPERTIES CAMRL_GENERIC_ISA ON)
camrl_add_test(nn_kernels_test SOURCES kernels_test.cc LIBS camrl_kernels_check camrl_nn LABELS nn)
