# tools/: the commands a user runs around the roles, and the one executable. Each tool uses
# the libraries of common/ and the roles' public headers; nothing below tools/ includes them.
#   run/      `camrl run`: starts replay, learner and actors, accounts for every chunk
#   report/   `camrl reproduce`: the paper's tables and figures through the real system
#   monitor/  `camrl monitor`: a live view of a running experiment
#   render/   `camrl render`, `camrl control`: pictures and videos of what an agent does
#   plot/     `camrl plot`: training curves from metrics.csv
#   bench/    `camrl bench nn|env|transport`
#   eval/     `camrl eval`
#   dataset/  `camrl dataset`
#   agents/   every agent the tools can name (built-in and learned)
#   python/   the Python module

# Every agent by name: the simulator's own and the learned ones, with the checkpoint inspector.
add_library(camrl_agents agents/agents.cc)
target_link_libraries(camrl_agents PUBLIC camrl_env
  PRIVATE camrl_network_agents camrl_pose camrl_onnx_agent camrl_onnx_model camrl_checkpoint)

# Every service's stats over time, written by `camrl run` and `camrl monitor --record`.
add_library(camrl_services_log run/run_services_log.cc)
target_link_libraries(camrl_services_log PUBLIC camrl_status camrl_messages PRIVATE camrl_tb)

add_library(camrl_run_cli run/run_command.cc run/run_plan.cc run/run_process.cc
  run/run_progress.cc run/run_orchestrator.cc run/run_accounting.cc run/run_in_process.cc run/accounting_command.cc)
target_link_libraries(camrl_run_cli PUBLIC camrl_cli_base camrl_messages camrl_proto_config
  PRIVATE camrl_config camrl_data camrl_progress camrl_transport camrl_services_log nlohmann_json::nlohmann_json
          camrl_actor_inproc camrl_replay_inproc camrl_learner_inproc camrl_inproc_hub)

add_library(camrl_plot plot/plot.cc)
target_link_libraries(camrl_plot PUBLIC camrl_status PRIVATE camrl_image camrl_opencv)
add_library(camrl_plot_cli plot/plot_command.cc)
target_link_libraries(camrl_plot_cli PUBLIC camrl_cli_base PRIVATE camrl_plot)
camrl_add_test(plot_test SOURCES plot/plot_test.cc LIBS camrl_plot camrl_opencv_codecs LABELS tb)

add_library(camrl_bench_cli bench/bench_nn_command.cc bench/bench_env_command.cc
  bench/bench_transport_command.cc bench/bench_transport.cc)
target_link_libraries(camrl_bench_cli PUBLIC camrl_cli_base
  PRIVATE camrl_nn camrl_kernels camrl_cpu_isa camrl_checkpoint camrl_env camrl_data camrl_opencv camrl_transport
          camrl_progress
          nlohmann_json::nlohmann_json)

add_library(camrl_eval_cli eval/eval_command.cc)
target_link_libraries(camrl_eval_cli PUBLIC camrl_cli_base
  PRIVATE camrl_agents camrl_env camrl_data camrl_opencv camrl_progress nlohmann_json::nlohmann_json)

add_library(camrl_dataset_cli dataset/dataset_command.cc)
target_link_libraries(camrl_dataset_cli PUBLIC camrl_cli_base PRIVATE camrl_data camrl_progress)

add_subdirectory(report)
add_subdirectory(render)
add_subdirectory(monitor)
add_subdirectory(python)

# The single user-facing executable: build/bin/camrl with subcommands.
add_library(camrl_cli_commands INTERFACE)
target_link_libraries(camrl_cli_commands INTERFACE
  camrl_dataset_cli camrl_eval_cli camrl_bench_cli camrl_replay_cli camrl_learner_cli camrl_actor_cli
  camrl_run_cli camrl_pose_cli camrl_export_cli camrl_plot_cli camrl_render_cli camrl_monitor_cli
  camrl_report_cli)
add_executable(camrl main.cc)
target_link_libraries(camrl PRIVATE camrl_cli_commands camrl_cpu_isa camrl_video)
