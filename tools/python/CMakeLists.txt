# tools/python: the Python module `camrl` (pybind11), built when pybind11 and the Python 3
# headers are found (deploy/setup.sh installs pybind11-dev and python3-dev, so a set-up
# machine always builds it). The package is assembled in BUILD/python/camrl: the .py files
# beside this file, copied at build time, and the extension _camrl.<abi>.so.
# deploy/setup.sh puts a .pth naming BUILD/python into Debian's site-packages.
#
# ctest `python_module` runs tests/python under /usr/bin/python3 -m pytest with that
# directory on PYTHONPATH; it is skipped (exit 77) only when the module is not built.

set(CAMRL_PYTHON_BUILT OFF)
# Not in a CAMRL_FUZZ build: a sanitizer-instrumented extension does not load into Python.
if(CAMRL_PYTHON AND NOT CAMRL_FUZZ)
  # Debian's interpreter first: the one setup.sh installs numpy, pytest and torch for
  # (a pyenv shim first on PATH is another interpreter; setup.sh says so).
  if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python3_EXECUTABLE /usr/bin/python3)
  endif()
  find_package(Python3 COMPONENTS Interpreter Development.Module)
  if(Python3_FOUND)
    find_package(pybind11 CONFIG QUIET)
  endif()
  if(Python3_FOUND AND pybind11_FOUND)
    set(CAMRL_PYTHON_BUILT ON)
  else()
    message(STATUS "camrl: Python module not built (pybind11: ${pybind11_FOUND}, Python3 headers: ${Python3_FOUND}); "
                   "deploy/setup.sh installs pybind11-dev python3-dev")
  endif()
endif()

set(CAMRL_PYTHON_DIR ${CMAKE_BINARY_DIR}/python)

if(CAMRL_PYTHON_BUILT)
  message(STATUS "camrl: Python module for ${Python3_EXECUTABLE} (${Python3_VERSION}) in ${CAMRL_PYTHON_DIR}/camrl")
  # NO_EXTRAS: no LTO of the one binding file (the libraries it links are not LTO objects).
  pybind11_add_module(camrl_python MODULE NO_EXTRAS camrl_module.cc)
  target_link_libraries(camrl_python PRIVATE camrl_env camrl_data camrl_network_agents camrl_pose camrl_checkpoint)
  set_target_properties(camrl_python PROPERTIES
    OUTPUT_NAME _camrl
    LIBRARY_OUTPUT_DIRECTORY ${CAMRL_PYTHON_DIR}/camrl)

  # The pure-Python part, copied beside the extension whenever a file changes.
  file(GLOB CAMRL_PY_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/camrl/*.py)
  set(CAMRL_PY_COPIES)
  foreach(src ${CAMRL_PY_SOURCES})
    get_filename_component(name ${src} NAME)
    set(dst ${CAMRL_PYTHON_DIR}/camrl/${name})
    add_custom_command(OUTPUT ${dst} COMMAND ${CMAKE_COMMAND} -E copy_if_different ${src} ${dst}
                       DEPENDS ${src} COMMENT "camrl python: ${name}" VERBATIM)
    list(APPEND CAMRL_PY_COPIES ${dst})
  endforeach()
  add_custom_target(camrl_python_files ALL DEPENDS ${CAMRL_PY_COPIES})
  add_dependencies(camrl_python camrl_python_files)

  # `cmake --install BUILD --component python` copies the package into a site-packages
  # directory (CAMRL_PYTHON_INSTALL_DIR), for a machine that keeps no build tree.
  if(NOT DEFINED CAMRL_PYTHON_INSTALL_DIR)
    set(CAMRL_PYTHON_INSTALL_DIR lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/dist-packages)
  endif()
  install(TARGETS camrl_python LIBRARY DESTINATION ${CAMRL_PYTHON_INSTALL_DIR}/camrl COMPONENT python
          EXCLUDE_FROM_ALL)
  install(FILES ${CAMRL_PY_SOURCES} DESTINATION ${CAMRL_PYTHON_INSTALL_DIR}/camrl COMPONENT python
          EXCLUDE_FROM_ALL)
endif()

if(CAMRL_BUILD_TESTS)
  if(CAMRL_PYTHON_BUILT)
    add_test(NAME python_module
             COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_SOURCE_DIR}/tests/python
             WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
    set_tests_properties(python_module PROPERTIES
      ENVIRONMENT "PYTHONPATH=${CAMRL_PYTHON_DIR};CAMRL_BIN=${CMAKE_BINARY_DIR}/bin/camrl;CAMRL_BUILD_DIR=${CMAKE_BINARY_DIR};PYTHONDONTWRITEBYTECODE=1"
      LABELS python
      TIMEOUT 300)
  else()
    add_test(NAME python_module
             COMMAND sh -c "echo 'python_module: skipped: this build has no Python module (pybind11-dev or python3-dev missing, CAMRL_PYTHON=OFF or CAMRL_FUZZ=ON)'; exit 77")
    set_tests_properties(python_module PROPERTIES SKIP_RETURN_CODE 77 LABELS python)
  endif()
endif()
