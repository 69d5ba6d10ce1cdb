# camrl: deep-RL camera-drone control on a DDS actor-learner architecture.
cmake_minimum_required(VERSION 3.20)
project(camrl LANGUAGES C CXX VERSION 0.1.0)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(CAMRL_PORTABLE "Build for a generic x86-64 CPU instead of -march=native" OFF)
option(CAMRL_BUILD_TESTS "Build the GoogleTest suites" ON)
option(CAMRL_FUZZ "Build libFuzzer targets (needs clang)" OFF)
option(CAMRL_DIAGNOSTICS "Build the diagnostic probes of tests/ (camrl_pin_probe, ...)" OFF)
option(CAMRL_PYTHON "Build the Python module (tools/python) when pybind11 and Python 3 headers are found" ON)
option(CAMRL_VIDEO "Read and write video files (OpenCV videoio and FFmpeg); OFF for the container image" ON)

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

add_compile_options(-Wall -Wextra -Wno-unused-parameter)
# Targets with the property CAMRL_GENERIC_ISA (the kernels of common/nn/kernels.h and the
# choice of their path, common/cpu) are compiled for the x86-64 baseline in every build:
# they choose their instruction set at run time.
if(NOT CAMRL_PORTABLE)
  add_compile_options($<$<NOT:$<BOOL:$<TARGET_PROPERTY:CAMRL_GENERIC_ISA>>>:-march=native>)
else()
  # Eigen's heap alignment as an AVX-512 build has it (64 bytes; SSE2 alone gives 16), so
  # the engine's buffers sit at one alignment whichever path runs on them: the kernels'
  # reductions peel by alignment, and results would otherwise depend on malloc.
  add_compile_definitions(EIGEN_MAX_ALIGN_BYTES=64)
endif()
set(CMAKE_CXX_FLAGS_RELEASE "-O3 -DNDEBUG")
# Every library is position-independent so the Python module (tools/python) can link the
# same static libraries the binary does. -fno-semantic-interposition keeps GCC inlining and
# calling directly across a library's own functions as it does for a position-independent
# executable (Debian's default), so the binary's code is unchanged in speed.
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  add_compile_options(-fno-semantic-interposition)
endif()
set(CMAKE_C_FLAGS_RELEASE "-O3 -DNDEBUG")

include(cmake/Dependencies.cmake)

if(CAMRL_BUILD_TESTS)
  enable_testing()
  include(GoogleTest)
endif()

# camrl_add_test(NAME SOURCES... LIBS ...): one GoogleTest executable under ctest.
function(camrl_add_test name)
  if(NOT CAMRL_BUILD_TESTS)
    return()
  endif()
  cmake_parse_arguments(T "" "" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main)
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  gtest_discover_tests(${name}
    WORKING_DIRECTORY ${CMAKE_SOURCE_DIR}
    # One variable only: gtest_discover_tests splits a ';'-list of them apart (and with
    # it the LABELS). Tests that run bin/camrl compile its path in (tests/harness.cc).
    PROPERTIES ENVIRONMENT "CAMRL_SOURCE_DIR=${CMAKE_SOURCE_DIR}"
               LABELS "${T_LABELS}"
    DISCOVERY_TIMEOUT 60)
endfunction()

add_subdirectory(fuzz)  # first: with CAMRL_FUZZ=ON it sets the sanitizer flags of every later directory
add_subdirectory(idl)
add_subdirectory(common)
add_subdirectory(replay)
add_subdirectory(learner)
add_subdirectory(actor)
add_subdirectory(tools)  # last of the code: the tools use the roles and the libraries
add_subdirectory(tests)

