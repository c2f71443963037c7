cmake_minimum_required(VERSION 3.25)
project(hitask VERSION 0.1.0 DESCRIPTION "Hierarchical inequality task control for impedance-controlled robots" LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(BUILD_SHARED_LIBS "Build shared libraries" ON)
option(HITASK_WERROR "Treat compiler warnings as errors" OFF)
option(HITASK_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(HITASK_EIGEN_NO_MALLOC "Define EIGEN_RUNTIME_NO_MALLOC so tests can forbid Eigen heap use on real-time paths" OFF)
option(HITASK_BUILD_TESTS "Build the GoogleTest suites" ON)
option(HITASK_BUILD_BENCHMARKS "Build the Google Benchmark suites" ON)
option(HITASK_BUILD_APPS "Build the hitask command-line tool" ON)
option(HITASK_BUILD_FUZZERS "Build the libFuzzer targets in fuzz/ (clang only; see scripts/fuzz.sh)" OFF)

include(GNUInstallDirs)
include(${PROJECT_SOURCE_DIR}/cmake/hitaskModule.cmake)
list(APPEND CMAKE_MODULE_PATH "${PROJECT_SOURCE_DIR}/cmake")

find_package(Eigen3 3.4 REQUIRED NO_MODULE)

# Compiler flags every hitask target gets (linked PRIVATE, never exported).
add_library(hitask_build_flags INTERFACE)
target_compile_options(hitask_build_flags INTERFACE -Wall -Wextra -Wpedantic
  $<$<BOOL:${HITASK_WERROR}>:-Werror>
  # Nothing in hitask is meant to be interposed: lets GCC inline and call directly within a
  # shared library (the solver's small kernels), as Clang does by default. Table II cycle -4 %.
  $<$<CXX_COMPILER_ID:GNU,Clang>:-fno-semantic-interposition>)
if(HITASK_SANITIZE)
  set(HITASK_SANITIZER_FLAGS -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  add_compile_options(${HITASK_SANITIZER_FLAGS})
  add_link_options(-fsanitize=address,undefined)
endif()
if(HITASK_EIGEN_NO_MALLOC)
  add_compile_definitions(EIGEN_RUNTIME_NO_MALLOC)
endif()
if(HITASK_BUILD_FUZZERS)
  add_compile_options(-fsanitize=fuzzer-no-link)  # coverage instrumentation for libFuzzer
endif()

# Modules in dependency order; each defines hitask::<module>.
foreach(module core solvers robots tasks)
  if(EXISTS "${PROJECT_SOURCE_DIR}/${module}/CMakeLists.txt")
    add_subdirectory(${module})
  endif()
endforeach()
if(HITASK_BUILD_APPS AND EXISTS "${PROJECT_SOURCE_DIR}/apps/CMakeLists.txt")
  add_subdirectory(apps)
endif()
if(HITASK_BUILD_BENCHMARKS AND EXISTS "${PROJECT_SOURCE_DIR}/bench/CMakeLists.txt")
  add_subdirectory(bench)
endif()
if(HITASK_BUILD_FUZZERS)
  add_subdirectory(fuzz)
endif()
if(HITASK_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
# The Python module (python/CMakeLists.txt decides HITASK_WITH_PYTHON); needs the apps' library.
if(EXISTS "${PROJECT_SOURCE_DIR}/python/CMakeLists.txt")
  add_subdirectory(python)
endif()

include(hitaskInstall)
