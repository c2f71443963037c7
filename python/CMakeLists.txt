# The `hitask` Python module (pybind11). HITASK_WITH_PYTHON defaults to ON when a Python 3
# interpreter with its development files and pybind11 are found; otherwise the module is skipped
# with a status message and the rest of the build is unaffected.

# Debian's numpy and pytest belong to the system interpreter, not to one found first on PATH
# (e.g. pyenv's). Another interpreter: -DPython3_EXECUTABLE=...
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python interpreter for the hitask module")
endif()
find_package(Python3 3.8 COMPONENTS Interpreter Development.Module QUIET)
if(Python3_FOUND)
  find_package(pybind11 2.6 CONFIG QUIET)
endif()

set(hitask_python_missing "")
if(NOT Python3_FOUND)
  set(hitask_python_missing "Python 3 interpreter and development files")
elseif(NOT pybind11_FOUND)
  set(hitask_python_missing "pybind11")
elseif(NOT TARGET hitask_app)
  set(hitask_python_missing "the apps library (HITASK_BUILD_APPS=ON)")
elseif(HITASK_SANITIZE OR HITASK_BUILD_FUZZERS)
  # An instrumented extension needs the sanitizer runtime preloaded into the interpreter.
  set(hitask_python_missing "a build without sanitizers")
endif()
if(hitask_python_missing STREQUAL "")
  option(HITASK_WITH_PYTHON "Build the hitask Python module (pybind11)" ON)
else()
  option(HITASK_WITH_PYTHON "Build the hitask Python module (pybind11)" OFF)
endif()
if(NOT HITASK_WITH_PYTHON OR NOT hitask_python_missing STREQUAL "")
  if(hitask_python_missing STREQUAL "")
    message(STATUS "hitask Python module: off (HITASK_WITH_PYTHON=OFF)")
  else()
    message(STATUS "hitask Python module: off (needs ${hitask_python_missing})")
  endif()
  return()
endif()
message(STATUS "hitask Python module: on (${Python3_EXECUTABLE}, pybind11 ${pybind11_VERSION})")

# The interpreter's own layout under the install prefix, e.g. lib/python3.11/dist-packages on
# Debian (on sys.path for the prefix /usr/local) or lib/python3.11/site-packages elsewhere.
if(Python3_SITEARCH MATCHES "dist-packages$")
  set(hitask_python_site dist-packages)
else()
  set(hitask_python_site site-packages)
endif()
set(HITASK_PYTHON_INSTALL_DIR
  "lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/${hitask_python_site}"
  CACHE STRING "Where `cmake --install` puts the hitask module, relative to the prefix")

# The module is a shared object, so the static apps library it links must be position-independent.
set_target_properties(hitask_app PROPERTIES POSITION_INDEPENDENT_CODE ON)

pybind11_add_module(hitask_python
  src/module.cpp
  src/bind_qp.cpp
  src/bind_robots.cpp
  src/bind_tasks.cpp
  src/python_task.cpp
  src/bind_resolver.cpp
  src/py_resolver.cpp
  src/bind_stack.cpp
  src/bind_scenario.cpp
  src/bind_replay.cpp)
target_link_libraries(hitask_python PRIVATE hitask_app hitask::core hitask::solvers hitask::robots
  hitask::tasks hitask_build_flags)
target_compile_definitions(hitask_python PRIVATE HITASK_VERSION="${PROJECT_VERSION}")
# Installed, the module finds the hitask libraries in <prefix>/<libdir> relative to itself.
file(RELATIVE_PATH hitask_python_to_libdir "/prefix/${HITASK_PYTHON_INSTALL_DIR}"
  "/prefix/${CMAKE_INSTALL_LIBDIR}")
set_target_properties(hitask_python PROPERTIES
  OUTPUT_NAME hitask
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}
  INSTALL_RPATH "$ORIGIN/${hitask_python_to_libdir}")
install(TARGETS hitask_python LIBRARY DESTINATION ${HITASK_PYTHON_INSTALL_DIR})

if(HITASK_BUILD_TESTS AND TARGET hitask)
  add_test(NAME python_tests
    COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/tests
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(python_tests PROPERTIES TIMEOUT 600
    ENVIRONMENT
    "PYTHONPATH=${CMAKE_CURRENT_BINARY_DIR};HITASK_CLI=$<TARGET_FILE:hitask>;MPLBACKEND=Agg;PYTHONDONTWRITEBYTECODE=1")
endif()
