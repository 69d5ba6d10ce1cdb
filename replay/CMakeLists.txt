# replay/: the replay-buffer service. camrl_replay_core (the table, limiter, ledger) and
# camrl_replay_server (the service logic over its ports, replay_ports.h) know nothing of DDS
# (only the plain message structs); camrl_replay_service wires the server to DDS.
add_library(camrl_replay_core replay_table.cc replay_snapshot.cc rate_limiter.cc chunk_ledger.cc)
target_link_libraries(camrl_replay_core PUBLIC camrl_messages camrl_status Threads::Threads)

add_library(camrl_replay_server replay_server.cc)
target_link_libraries(camrl_replay_server PUBLIC camrl_replay_core camrl_messages camrl_config Threads::Threads)

add_library(camrl_replay_inproc inproc_ports.cc)
target_link_libraries(camrl_replay_inproc PUBLIC camrl_replay_server camrl_inproc_hub)

add_library(camrl_replay_service replay_service.cc dds_ports.cc)
target_link_libraries(camrl_replay_service PUBLIC camrl_replay_server camrl_transport camrl_config)

add_library(camrl_replay_cli replay_command.cc)
target_link_libraries(camrl_replay_cli PUBLIC camrl_cli_base camrl_cli_experiment camrl_replay_service camrl_config)

camrl_add_test(replay_table_test SOURCES replay_table_test.cc LIBS camrl_replay_core)
camrl_add_test(rate_limiter_test SOURCES rate_limiter_test.cc LIBS camrl_replay_core)
# The server through the in-process ports (no DDS): stalls, back-pressure, flow, stop.
camrl_add_test(replay_server_test SOURCES replay_server_test.cc
  LIBS camrl_replay_inproc camrl_actor_inproc camrl_learner_inproc camrl_config LABELS replay)
camrl_add_test(replay_service_test SOURCES replay_service_test.cc LIBS camrl_replay_service LABELS dds)
camrl_add_test(chunk_ledger_test SOURCES chunk_ledger_test.cc LIBS camrl_replay_core)
camrl_add_test(replay_restore_test SOURCES replay_restore_test.cc LIBS camrl_replay_core)
