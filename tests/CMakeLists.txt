# tests/: multi-process tests (real processes on loopback, one DDS domain id each).
# They run build/bin/camrl (or $CAMRL_BIN) and a rogue publisher.
add_executable(camrl_test_rogue rogue_publisher.cc)
target_link_libraries(camrl_test_rogue PRIVATE camrl_transport)
set_target_properties(camrl_test_rogue PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)

# Diagnostics, not tests, built only with -DCAMRL_DIAGNOSTICS=ON (they answer one question
# each about a result; nothing in the suite runs them).
if(CAMRL_DIAGNOSTICS)
# The untrained DDPG actor's commands per learner seed.
add_executable(camrl_initial_actor_probe initial_actor_probe.cc)
target_link_libraries(camrl_initial_actor_probe PRIVATE camrl_env camrl_data camrl_nn)
set_target_properties(camrl_initial_actor_probe PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)

# A trained DDPG checkpoint's actor, critic and simulator at the
# final states of pinned-zoom episodes (docs/notes/results-history.md, "What holds the pin").
add_executable(camrl_pin_probe pin_probe.cc)
target_link_libraries(camrl_pin_probe PRIVATE camrl_network_agents camrl_env camrl_data camrl_nn camrl_checkpoint
  camrl_replay_core CLI11::CLI11)
set_target_properties(camrl_pin_probe PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
endif()

add_library(camrl_test_harness harness.cc cluster.cc)
target_link_libraries(camrl_test_harness PUBLIC camrl_run_cli camrl_transport PRIVATE camrl_data)
target_compile_definitions(camrl_test_harness PRIVATE CAMRL_TESTS_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  CAMRL_TESTS_DEFAULT_BIN="${CMAKE_BINARY_DIR}/bin/camrl")

camrl_add_test(distributed_test SOURCES distributed_test.cc
               LIBS camrl_test_harness nlohmann_json::nlohmann_json LABELS multiprocess)
camrl_add_test(clean_stop_test SOURCES clean_stop_test.cc LIBS camrl_test_harness LABELS multiprocess)
# run.lockstep (DDS domains 213, 214 and 217).
camrl_add_test(lockstep_test SOURCES lockstep_test.cc LIBS camrl_test_harness LABELS multiprocess)

if(CAMRL_BUILD_TESTS)
  target_compile_definitions(distributed_test PRIVATE
    CAMRL_ROGUE_BIN="$<TARGET_FILE:camrl_test_rogue>")
  # The processes under test must be built with the tests.
  add_dependencies(distributed_test camrl camrl_test_rogue)
  add_dependencies(clean_stop_test camrl)
  add_dependencies(lockstep_test camrl)
endif()

# A real `camrl run`'s TensorBoard events against its CSV records (DDS domain 218).
camrl_add_test(tensorboard_events_test SOURCES tensorboard_events_test.cc
               LIBS camrl_test_harness camrl_tb_event_check LABELS multiprocess)
if(CAMRL_BUILD_TESTS)
  add_dependencies(tensorboard_events_test camrl)
endif()

# Unit tests of `camrl run`'s plan, progress line and services record (sources beside the
# code in tools/run).
camrl_add_test(run_plan_test SOURCES ${CMAKE_SOURCE_DIR}/tools/run/run_plan_test.cc
               LIBS camrl_run_cli LABELS run)
camrl_add_test(run_services_log_test SOURCES ${CMAKE_SOURCE_DIR}/tools/run/run_services_log_test.cc
               LIBS camrl_services_log camrl_tb camrl_tb_event_check camrl_proto_tb_event LABELS run)

# Across hosts (network namespaces; need root, skip otherwise), DDS Security and
# the container files. DDS domain ids 220-229.
add_library(camrl_test_netns netns.cc)
target_link_libraries(camrl_test_netns PUBLIC camrl_status)
camrl_add_test(multihost_test SOURCES multihost_test.cc
               LIBS camrl_test_compose camrl_test_netns nlohmann_json::nlohmann_json LABELS multihost)
if(CAMRL_BUILD_TESTS)
  add_dependencies(multihost_test camrl)
endif()
add_library(camrl_test_compose compose_yaml.cc compose_services.cc)
target_link_libraries(camrl_test_compose PUBLIC camrl_test_harness)
camrl_add_test(compose_test SOURCES compose_test.cc LIBS camrl_test_compose LABELS compose)
if(CAMRL_BUILD_TESTS)
  add_dependencies(compose_test camrl)
endif()
camrl_add_test(security_test SOURCES security_test.cc
               LIBS camrl_test_harness nlohmann_json::nlohmann_json LABELS security)
if(CAMRL_BUILD_TESTS)
  target_compile_definitions(security_test PRIVATE CAMRL_ROGUE_BIN="$<TARGET_FILE:camrl_test_rogue>")
  add_dependencies(security_test camrl camrl_test_rogue)
endif()

# SIGKILL of an actor, the learner, the replay in the middle of `camrl run`
# (DDS domains 210-212).
camrl_add_test(fault_test SOURCES fault_test.cc
               LIBS camrl_test_harness nlohmann_json::nlohmann_json LABELS fault multiprocess)
if(CAMRL_BUILD_TESTS)
  add_dependencies(fault_test camrl)
endif()

# Bad input at the command line (malformed config, missing data, wrong checkpoint): one
# clear stderr line and a non-zero exit from bin/camrl.
camrl_add_test(bad_input_test SOURCES bad_input_test.cc
               LIBS camrl_test_harness camrl_checkpoint camrl_nn LABELS bad_input)
if(CAMRL_BUILD_TESTS)
  add_dependencies(bad_input_test camrl)
endif()

# A diagnostic, not a test: N DDPG updates of a config's learner with every input and state
# written out, for tests/reference/update_crosscheck.py (PyTorch) to replay.
add_executable(camrl_ddpg_update_dump reference/ddpg_update_dump.cc)
target_link_libraries(camrl_ddpg_update_dump PRIVATE camrl_learner camrl_config nlohmann_json::nlohmann_json)
set_target_properties(camrl_ddpg_update_dump PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
if(CAMRL_BUILD_TESTS)
  # camrl's DDPG update against the PyTorch reference's (skipped without python3-torch or
  # the real HPID; tests/reference/README.md).
  add_test(NAME reference_update_crosscheck
           COMMAND ${CMAKE_SOURCE_DIR}/tests/reference/crosscheck_test.sh
                   $<TARGET_FILE:camrl_ddpg_update_dump> ${CMAKE_SOURCE_DIR})
  set_tests_properties(reference_update_crosscheck PROPERTIES SKIP_RETURN_CODE 77 LABELS reference TIMEOUT 300)
endif()

# A diagnostic (-DCAMRL_DIAGNOSTICS=ON): an exported model (OpenCV DNN) against camrl's
# inference of the checkpoint it came from, on evaluation frames (docs/DEPLOY.md, "Deploying
# an exported agent").
if(CAMRL_DIAGNOSTICS)
add_executable(camrl_onnx_probe onnx_probe.cc)
target_link_libraries(camrl_onnx_probe PRIVATE camrl_network_agents camrl_onnx_agent camrl_env camrl_data camrl_nn
  camrl_checkpoint CLI11::CLI11)
set_target_properties(camrl_onnx_probe PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
endif()

# No include or link dependency from a lower layer (common/, then the roles) to a higher one.
if(CAMRL_BUILD_TESTS)
  add_test(NAME layering COMMAND ${CMAKE_SOURCE_DIR}/tests/layering_test.sh ${CMAKE_SOURCE_DIR})
  set_tests_properties(layering PROPERTIES LABELS unit)
endif()

# The kernels' instruction-set path from outside: the selftest on this CPU and on QEMU CPU
# models (skipped without qemu-user), CAMRL_ISA's refusals, and the binaries' disassembly.
camrl_add_test(isa_dispatch_test SOURCES isa_dispatch_test.cc LIBS camrl_cpu_isa LABELS unit)
if(CAMRL_BUILD_TESTS)
  target_compile_definitions(isa_dispatch_test PRIVATE
    CAMRL_KERNELS_SELFTEST_BIN="$<TARGET_FILE:camrl_kernels_selftest>"
    CAMRL_TEST_CAMRL_BIN="$<TARGET_FILE:camrl>"
    CAMRL_PORTABLE_BUILD=$<BOOL:${CAMRL_PORTABLE}>)
  add_dependencies(isa_dispatch_test camrl camrl_kernels_selftest)
endif()

# The container deployment end to end (deploy/docker/test.sh: image build, the compose stack
# to the end, then again with an actor killed; DDS domain 228 inside the stack's own
# network). Skipped (exit 77) where no Docker daemon answers.
if(CAMRL_BUILD_TESTS)
  add_test(NAME docker_deploy COMMAND ${CMAKE_SOURCE_DIR}/deploy/docker/test.sh)
  set_tests_properties(docker_deploy PROPERTIES SKIP_RETURN_CODE 77 LABELS docker TIMEOUT 5400)
endif()
