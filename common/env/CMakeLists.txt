# camrl_env: the simulators (DCS, CCS, CCS continuous), rewards, VecEnv, agents and the
# evaluation protocol. Depends on the data model only; no OpenCV on the stepping path.
add_library(camrl_env
  reward.cc env_data.cc env.cc dcs_env.cc ccs_env.cc crop_resize.cc vec_env.cc agent.cc
  evaluate.cc)
# The observation tensor's conversion comes from the NN kernels' table (its per-CPU path);
# camrl_kernels is a leaf (no Eigen in its header), not the NN engine.
target_link_libraries(camrl_env PUBLIC camrl_status camrl_data camrl_cpu_isa
  PRIVATE camrl_kernels camrl_crop_resize_vbmi nlohmann_json::nlohmann_json)
# The crop-resize's AVX-512 VBMI path (crop_resize_vbmi.cc), taken at run time.
add_library(camrl_crop_resize_vbmi crop_resize_vbmi.cc)
target_include_directories(camrl_crop_resize_vbmi PRIVATE ${CMAKE_SOURCE_DIR})
target_compile_options(camrl_crop_resize_vbmi PRIVATE -mavx512f -mavx512bw -mavx512vl -mavx512vbmi)
set_target_properties(camrl_crop_resize_vbmi PROPERTIES CAMRL_GENERIC_ISA ON)

# env.* of a config -> EnvOptions, shared by the actor and the learner's evaluation.
add_library(camrl_env_config env_config.cc)
target_link_libraries(camrl_env_config PUBLIC camrl_env camrl_proto_config)

# The learned-agent hook (agent.h, AddLearnedAgents): a component that defines the target
# camrl_learned_agents provides it; otherwise this default adds nothing.
add_library(camrl_no_learned_agents no_learned_agents.cc)
target_link_libraries(camrl_no_learned_agents PUBLIC camrl_env)

add_library(camrl_env_cli eval_command.cc bench_env_command.cc)
target_link_libraries(camrl_env_cli
  PUBLIC camrl_cli_base
  PRIVATE camrl_env camrl_data camrl_opencv nlohmann_json::nlohmann_json camrl_progress
          $<IF:$<TARGET_EXISTS:camrl_learned_agents>,camrl_learned_agents,camrl_no_learned_agents>)

camrl_add_test(env_test SOURCES reward_test.cc dcs_test.cc ccs_test.cc vec_env_test.cc crop_resize_test.cc
               LIBS camrl_env camrl_opencv)
camrl_add_test(evaluate_test SOURCES evaluate_test.cc LIBS camrl_env camrl_data)
