# Configuration (protobuf text format): parse + validate ExperimentConfig.
add_library(camrl_config config.cc)
target_link_libraries(camrl_config PUBLIC camrl_status camrl_proto_config)

camrl_add_test(config_test SOURCES config_test.cc LIBS camrl_config)

# The config's network architecture as the NN's options (kept out of camrl_config, which
# the NN-free tools link).
add_library(camrl_config_trunk trunk_options.cc)
target_link_libraries(camrl_config_trunk PUBLIC camrl_status camrl_nn camrl_proto_config)
camrl_add_test(trunk_options_test SOURCES trunk_options_test.cc LIBS camrl_config_trunk)
