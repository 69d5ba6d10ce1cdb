# common/nn: the NN engine. camrl_nn depends on Eigen and the standard library only
# (plus camrl_status); protobuf stays in camrl_checkpoint.
# GCC 12 reports false positives inside Eigen's AVX-512 intrinsics.
add_compile_options(-Wno-maybe-uninitialized)

add_library(camrl_nn
  tensor.cc params.cc layers.cc conv.cc trunk.cc network.cc losses.cc optimizer.cc
  learner_state.cc thread_pool.cc ddqn_learner.cc ddpg_learner.cc pose_regressor.cc augment.cc)
target_link_libraries(camrl_nn PUBLIC camrl_status Eigen3::Eigen Threads::Threads)

add_library(camrl_checkpoint checkpoint/checkpoint.cc)
target_link_libraries(camrl_checkpoint PUBLIC camrl_nn PRIVATE camrl_atomic_file camrl_proto_checkpoint)

camrl_add_test(nn_layers_test SOURCES layers_test.cc LIBS camrl_nn LABELS nn)
camrl_add_test(nn_network_test SOURCES network_test.cc LIBS camrl_nn LABELS nn)
camrl_add_test(nn_dueling_test SOURCES dueling_test.cc LIBS camrl_nn LABELS nn)
camrl_add_test(nn_augment_test SOURCES augment_test.cc LIBS camrl_nn LABELS nn)
camrl_add_test(nn_optimizer_test SOURCES optimizer_test.cc LIBS camrl_nn LABELS nn)
camrl_add_test(nn_learner_test SOURCES learner_test.cc LIBS camrl_nn LABELS nn)
camrl_add_test(nn_checkpoint_test SOURCES checkpoint/checkpoint_test.cc
               LIBS camrl_checkpoint camrl_nn LABELS nn)
