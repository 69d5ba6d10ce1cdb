# learner/: the learner service (camrl_learner), its DDS wiring and command
# (camrl_learner_cli), and the learned agents of `camrl eval` (camrl_learned_agents).

# The greedy network agents, shared by the learner's evaluation and `camrl eval`.
add_library(camrl_network_agents network_agents.cc)
target_link_libraries(camrl_network_agents PUBLIC camrl_env camrl_nn camrl_checkpoint)

# The AddLearnedAgents hook (common/env/agent.h): "dqn" and "ddpg".
# The pose-regression baseline: supervised training, control rule, agent.
add_library(camrl_pose pose_training.cc)
target_link_libraries(camrl_pose PUBLIC camrl_network_agents camrl_env camrl_nn camrl_checkpoint)

add_library(camrl_pose_cli pose_command.cc)
target_link_libraries(camrl_pose_cli PUBLIC camrl_cli_base PRIVATE camrl_pose camrl_data camrl_progress)

# The AddLearnedAgents hook (common/env/agent.h): "dqn", "ddpg", "pose-regression".
add_library(camrl_learned_agents learned_agents.cc)
target_link_libraries(camrl_learned_agents PUBLIC camrl_env PRIVATE camrl_network_agents camrl_pose)

# The service logic, transport-free: batches in through BatchSource, outputs through
# ServiceLink (learner_service.h). Uses the DDS-free message structs only.
add_library(camrl_learner
  learner_core.cc run_dir.cc eval_report.cc splits.cc learner_service.cc)
target_link_libraries(camrl_learner
  PUBLIC camrl_network_agents camrl_env camrl_env_config camrl_nn camrl_checkpoint camrl_messages camrl_config
         camrl_data camrl_tb
  PRIVATE nlohmann_json::nlohmann_json)

add_library(camrl_learner_cli learner_command.cc dds_link.cc)
target_link_libraries(camrl_learner_cli PUBLIC camrl_cli_base camrl_cli_experiment PRIVATE camrl_learner camrl_transport camrl_config)

camrl_add_test(learner_test
  SOURCES network_agents_test.cc learner_core_test.cc run_dir_test.cc eval_report_test.cc
          learner_service_test.cc
  LIBS camrl_learner camrl_env camrl_config camrl_tb_event_check nlohmann_json::nlohmann_json
  LABELS learner)

camrl_add_test(pose_test
  SOURCES pose_training_test.cc
  LIBS camrl_pose camrl_data camrl_env
  LABELS learner)
