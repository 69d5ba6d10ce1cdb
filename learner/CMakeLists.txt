# learner/: the learner service (camrl_learner), its DDS wiring and command
# (camrl_learner_cli), and the greedy network agents the tools load from checkpoints.

# The greedy network agents, shared by the learner's evaluation and `camrl eval`.
add_library(camrl_network_agents network_agents.cc)
target_link_libraries(camrl_network_agents PUBLIC camrl_env camrl_nn camrl_checkpoint)

# The pose-regression baseline: supervised training, control rule, agent.
add_library(camrl_pose pose_training.cc)
target_link_libraries(camrl_pose PUBLIC camrl_network_agents camrl_env camrl_nn camrl_checkpoint)

add_library(camrl_pose_cli pose_command.cc)
target_link_libraries(camrl_pose_cli PUBLIC camrl_cli_base PRIVATE camrl_pose camrl_data camrl_progress)

# `camrl export`: a learner checkpoint's greedy policy as an ONNX model (no OpenCV).
add_library(camrl_onnx_export onnx_export.cc)
target_link_libraries(camrl_onnx_export PUBLIC camrl_network_agents camrl_onnx_model camrl_env camrl_nn
  PRIVATE camrl_checkpoint)
target_compile_definitions(camrl_onnx_export PRIVATE CAMRL_VERSION="${PROJECT_VERSION}")

add_library(camrl_export_cli export_command.cc)
target_link_libraries(camrl_export_cli PUBLIC camrl_cli_base PRIVATE camrl_onnx_export)

# The service logic, transport-free: batches in through BatchSource, outputs through
# ServiceLink (learner_service.h). Uses the DDS-free message structs only.
add_library(camrl_learner
  learner_core.cc run_dir.cc eval_report.cc splits.cc learner_service.cc)
target_link_libraries(camrl_learner
  PUBLIC camrl_network_agents camrl_env camrl_env_config camrl_nn camrl_checkpoint camrl_messages camrl_config
         camrl_config_trunk camrl_data camrl_progress camrl_tb
  PRIVATE nlohmann_json::nlohmann_json)

# The service over the in-process hub (inproc_link.h): `camrl run --in-process`, tests.
add_library(camrl_learner_inproc inproc_link.cc)
target_link_libraries(camrl_learner_inproc PUBLIC camrl_learner camrl_inproc_hub camrl_messages)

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

# The exporter checked against OpenCV DNN (outputs on real env frames, the evaluation
# protocol, bad files); tiny checkpoints are made in the test.
camrl_add_test(onnx_export_test
  SOURCES onnx_export_test.cc
  LIBS camrl_onnx_export camrl_onnx_agent camrl_network_agents camrl_checkpoint camrl_env camrl_data LABELS onnx)
if(CAMRL_BUILD_TESTS)
  target_compile_definitions(onnx_export_test PRIVATE CAMRL_ONNX_TEST_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
    CAMRL_ONNX_TEST_BIN="${CMAKE_BINARY_DIR}/bin/camrl")
  add_dependencies(onnx_export_test camrl)
endif()

# The exported files pass ONNX's own checker (python3-onnx; skipped without it). The
# fixture program writes a DQN, a dueling and a DDPG model; the script also exports the
# committed DDPG checkpoint through bin/camrl.
if(CAMRL_BUILD_TESTS)
  add_executable(camrl_onnx_fixture onnx_fixture.cc)
  target_link_libraries(camrl_onnx_fixture PRIVATE camrl_onnx_export camrl_nn)
  set_target_properties(camrl_onnx_fixture PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  add_test(NAME onnx_checker_test
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/onnx_checker_test.sh
            $<TARGET_FILE:camrl_onnx_fixture> $<TARGET_FILE:camrl>
            ${CMAKE_SOURCE_DIR}/tests/data/ccs_cont_hint_g01_synth.ckpt ${CMAKE_BINARY_DIR}/onnx_checker)
  set_tests_properties(onnx_checker_test PROPERTIES SKIP_RETURN_CODE 77 LABELS onnx TIMEOUT 120)
  add_dependencies(camrl_onnx_fixture camrl)
endif()
