# fuzz/: libFuzzer targets for every parser of outside input, and their regression test.
#
# Each fuzz_<name>.cc defines one entry point camrl::fuzz::Fuzz<Name>(data, size) (the
# production parsers and validators, plus round-trip checks that abort on disagreement)
# and, under CAMRL_LIBFUZZER, the LLVMFuzzerTestOneInput that calls it.
#  - Every build: fuzz_regression_test (label "fuzz"), which runs fuzz/corpus/<name>/* and
#    fuzz/crashes/<name>/* through the same entry points.
#  - CAMRL_FUZZ=ON (clang only; deploy/fuzz.sh configures build-fuzz): every directory
#    added after this one is compiled with -fsanitize=fuzzer-no-link,address,undefined
#    (hence add_subdirectory(fuzz) comes first in the top-level CMakeLists.txt) and
#    BUILD/fuzz/fuzz_<name> executables are built.
set(CAMRL_FUZZ_NAMES config checkpoint hpid messages)
# The libraries each entry point exercises. fuzz_messages links the generated DDS types
# (camrl_idl_dds) to build wire structs, as only common/transport otherwise does.
set(CAMRL_FUZZ_LIBS_config camrl_config)
set(CAMRL_FUZZ_LIBS_checkpoint camrl_checkpoint camrl_nn camrl_proto_checkpoint)
set(CAMRL_FUZZ_LIBS_hpid camrl_data)
set(CAMRL_FUZZ_LIBS_messages camrl_messages camrl_transport camrl_idl_dds camrl_checkpoint protobuf::libprotobuf)

if(CAMRL_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "CAMRL_FUZZ=ON needs clang (libFuzzer): configure a separate build "
                        "directory with CC=clang CXX=clang++, e.g. bash deploy/fuzz.sh")
  endif()
  set(camrl_fuzz_san "-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer -g")
  set(CMAKE_C_FLAGS "${CMAKE_C_FLAGS} ${camrl_fuzz_san}")
  set(CMAKE_CXX_FLAGS "${CMAKE_CXX_FLAGS} ${camrl_fuzz_san}")
  set(CMAKE_C_FLAGS "${CMAKE_C_FLAGS}" PARENT_SCOPE)
  set(CMAKE_CXX_FLAGS "${CMAKE_CXX_FLAGS}" PARENT_SCOPE)
  set(CMAKE_EXE_LINKER_FLAGS "${CMAKE_EXE_LINKER_FLAGS} -fsanitize=address,undefined" PARENT_SCOPE)

  foreach(name ${CAMRL_FUZZ_NAMES})
    add_executable(fuzz_${name} fuzz_${name}.cc)
    target_compile_definitions(fuzz_${name} PRIVATE CAMRL_LIBFUZZER)
    target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer,address,undefined)
    target_link_libraries(fuzz_${name} PRIVATE ${CAMRL_FUZZ_LIBS_${name}})
    set_target_properties(fuzz_${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz)
  endforeach()
  add_custom_target(camrl_fuzz_all)
  foreach(name ${CAMRL_FUZZ_NAMES})
    add_dependencies(camrl_fuzz_all fuzz_${name})
  endforeach()
endif()

# FuzzedDataProvider.h is a header of clang's runtime (libclang-rt-14-dev, deploy/setup.sh);
# gcc builds get a copy of that one header (clang's whole include directory would
# replace gcc's stddef.h and friends).
file(GLOB camrl_clang_include_dirs /usr/lib/llvm-*/lib/clang/*/include)
find_file(CAMRL_FUZZED_DATA_PROVIDER_H fuzzer/FuzzedDataProvider.h PATHS ${camrl_clang_include_dirs})
set(CAMRL_FUZZED_DATA_PROVIDER_DIR ${CMAKE_CURRENT_BINARY_DIR}/include)
if(CAMRL_FUZZED_DATA_PROVIDER_H)
  configure_file(${CAMRL_FUZZED_DATA_PROVIDER_H} ${CAMRL_FUZZED_DATA_PROVIDER_DIR}/fuzzer/FuzzedDataProvider.h COPYONLY)
elseif(NOT CAMRL_BUILD_TESTS)
  return()  # without the tests nothing below is built, so the missing header is no news
else()
  message(WARNING "fuzzer/FuzzedDataProvider.h not found (install libclang-rt-14-dev): "
                  "fuzz_regression_test is not built")
  return()
endif()

set(camrl_fuzz_entry_sources)
set(camrl_fuzz_libs)
foreach(name ${CAMRL_FUZZ_NAMES})
  list(APPEND camrl_fuzz_entry_sources fuzz_${name}.cc)
  list(APPEND camrl_fuzz_libs ${CAMRL_FUZZ_LIBS_${name}})
endforeach()
list(REMOVE_DUPLICATES camrl_fuzz_libs)
camrl_add_test(fuzz_regression_test SOURCES regression_test.cc ${camrl_fuzz_entry_sources}
               LIBS ${camrl_fuzz_libs} LABELS fuzz)
if(TARGET fuzz_regression_test)
  target_include_directories(fuzz_regression_test SYSTEM PRIVATE ${CAMRL_FUZZED_DATA_PROVIDER_DIR})
endif()

# The generator of the binary seeds (run by hand, see make_seeds.cc).
add_executable(fuzz_make_seeds EXCLUDE_FROM_ALL make_seeds.cc ${camrl_fuzz_entry_sources})
target_link_libraries(fuzz_make_seeds PRIVATE ${camrl_fuzz_libs})
target_include_directories(fuzz_make_seeds SYSTEM PRIVATE ${CAMRL_FUZZED_DATA_PROVIDER_DIR})
set_target_properties(fuzz_make_seeds PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz)
