# Configuration (protobuf text format): parse + validate ExperimentConfig.
add_library(camrl_config config.cc)
target_link_libraries(camrl_config PUBLIC camrl_status camrl_proto_config)

camrl_add_test(config_test SOURCES config_test.cc LIBS camrl_config)
