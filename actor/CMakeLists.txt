# actor/: the actor service. camrl_actor is the loop and its logic (schedules, chunking,
# policy) over its ports (actor_ports.h), DDS-free; camrl_actor_inproc its ports over the
# in-process hub; camrl_actor_cli the `camrl actor` subcommand with the DDS ports.
add_library(camrl_actor exploration.cc chunk_builder.cc policy.cc actor.cc)
target_link_libraries(camrl_actor
  PUBLIC camrl_status camrl_env camrl_nn camrl_messages camrl_proto_config
  PRIVATE camrl_env_config camrl_config_trunk camrl_checkpoint Threads::Threads)

add_library(camrl_actor_inproc inproc_ports.cc)
target_link_libraries(camrl_actor_inproc PUBLIC camrl_actor camrl_inproc_hub camrl_messages)

add_library(camrl_actor_cli actor_command.cc dds_ports.cc)
target_link_libraries(camrl_actor_cli PUBLIC camrl_cli_base camrl_cli_experiment
  PRIVATE camrl_actor camrl_config camrl_data camrl_env camrl_transport)

camrl_add_test(actor_test SOURCES exploration_test.cc chunk_builder_test.cc policy_test.cc actor_options_test.cc
               LIBS camrl_actor camrl_env_config camrl_checkpoint camrl_config LABELS actor)

# The loop over the in-process ports against a real replay server (no DDS).
camrl_add_test(actor_loop_test SOURCES actor_loop_test.cc
               LIBS camrl_actor camrl_actor_inproc camrl_replay_inproc camrl_config LABELS actor)
