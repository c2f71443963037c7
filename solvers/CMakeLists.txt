# The QP backends and their registry. Optional backends: ON by default when their library is
# found; an explicit ON without the library is a configure error.

# --- in-house active-set solver (always built) ---
set(HITASK_SOLVER_SOURCES
  src/registry.cpp
  src/active_set_backend.cpp
  src/active_set_solver.cpp
  src/active_set_dual.cpp
  src/active_set_equilibration.cpp
  src/active_set_farkas.cpp
  src/active_set_fixed_variables.cpp
  src/active_set_least_distance.cpp
  src/active_set_retry.cpp
  src/active_set_settings.cpp
  src/active_set_slack_elimination.cpp
  src/ldl_working_set.cpp
  src/sparse_ldl_ip_settings.cpp)

# --- Ipopt (HITASK_WITH_IPOPT) and NLopt (HITASK_WITH_NLOPT) ---
# Each option is AUTO by default: the backend is built when its library is found and replaced by
# a stub otherwise. ON makes the library required (configure fails naming the Debian package),
# OFF always builds the stub. The backend's name exists in every build (see registry.cpp).
set(HITASK_WITH_IPOPT AUTO CACHE STRING
  "Ipopt QP backend: AUTO (build when found), ON (required), OFF (stub)")
set(HITASK_WITH_NLOPT AUTO CACHE STRING
  "NLopt QP backends: AUTO (build when found), ON (required), OFF (stub)")
# SuiteSparse (HITASK_WITH_SUITESPARSE): the sparse interior-point backend links only LDL
# (LGPL-2.1+), AMD (BSD-3) and SuiteSparse_config, never CHOLMOD, UMFPACK or SPQR (Debian builds
# CHOLMOD with its GPL modules; docs/backends.md). A ctest checks the linked libraries.
set(HITASK_WITH_SUITESPARSE AUTO CACHE STRING
  "SuiteSparse LDL/AMD sparse QP backend: AUTO (build when found), ON (required), OFF (stub)")
set_property(CACHE HITASK_WITH_IPOPT PROPERTY STRINGS AUTO ON OFF)
set_property(CACHE HITASK_WITH_SUITESPARSE PROPERTY STRINGS AUTO ON OFF)
set_property(CACHE HITASK_WITH_NLOPT PROPERTY STRINGS AUTO ON OFF)

# hitask_backend_request(<option> <found> <package>): sets HITASK_<...>_ENABLED in the caller.
function(hitask_backend_request option found package)
  string(TOUPPER "${${option}}" value)
  if(value STREQUAL "AUTO")
    set(enabled ${found})
  elseif(${option})
    if(NOT found)
      message(FATAL_ERROR "${option}=ON but the library was not found; install the Debian "
        "package ${package} (or configure with -D${option}=OFF)")
    endif()
    set(enabled TRUE)
  else()
    set(enabled FALSE)
  endif()
  set(${option}_ENABLED ${enabled} PARENT_SCOPE)
  if(enabled)
    message(STATUS "hitask: ${option}: backend built")
  else()
    message(STATUS "hitask: ${option}: stub only (${option}=${${option}}, package ${package})")
  endif()
endfunction()

set(HITASK_IPOPT_FOUND FALSE)
if(HITASK_WITH_IPOPT)  # AUTO or ON
  find_package(PkgConfig QUIET)
  if(PkgConfig_FOUND)
    pkg_check_modules(HITASK_IPOPT QUIET IMPORTED_TARGET ipopt)
  endif()
endif()
hitask_backend_request(HITASK_WITH_IPOPT "${HITASK_IPOPT_FOUND}" coinor-libipopt-dev)

set(HITASK_NLOPT_FOUND FALSE)
if(HITASK_WITH_NLOPT)  # AUTO or ON
  # Debian's libnlopt-dev ships the CMake config (target NLopt::nlopt, the C library);
  # libnlopt-cxx-dev adds nlopt.hpp, a header-only C++ wrapper over that C API.
  find_package(NLopt CONFIG QUIET)
  find_path(HITASK_NLOPT_HPP_DIR nlopt.hpp HINTS ${NLOPT_INCLUDE_DIRS})
  if(TARGET NLopt::nlopt AND HITASK_NLOPT_HPP_DIR)
    set(HITASK_NLOPT_FOUND TRUE)
  endif()
endif()
hitask_backend_request(HITASK_WITH_NLOPT "${HITASK_NLOPT_FOUND}" libnlopt-cxx-dev)

set(HITASK_SUITESPARSE_FOUND FALSE)
if(HITASK_WITH_SUITESPARSE)  # AUTO or ON
  find_path(HITASK_SUITESPARSE_INCLUDE_DIR suitesparse/ldl.h)
  find_library(HITASK_LDL_LIBRARY ldl)
  find_library(HITASK_AMD_LIBRARY amd)
  find_library(HITASK_SUITESPARSECONFIG_LIBRARY suitesparseconfig)
  if(HITASK_SUITESPARSE_INCLUDE_DIR AND EXISTS "${HITASK_SUITESPARSE_INCLUDE_DIR}/suitesparse/amd.h"
     AND HITASK_LDL_LIBRARY AND HITASK_AMD_LIBRARY AND HITASK_SUITESPARSECONFIG_LIBRARY)
    set(HITASK_SUITESPARSE_FOUND TRUE)
  endif()
endif()
hitask_backend_request(HITASK_WITH_SUITESPARSE "${HITASK_SUITESPARSE_FOUND}" libsuitesparse-dev)

if(HITASK_WITH_IPOPT_ENABLED)
  list(APPEND HITASK_SOLVER_SOURCES src/ipopt_backend.cpp src/ipopt_qp_tnlp.cpp)
else()
  list(APPEND HITASK_SOLVER_SOURCES src/no_ipopt.cpp)
endif()
if(HITASK_WITH_NLOPT_ENABLED)
  list(APPEND HITASK_SOLVER_SOURCES src/nlopt_backend.cpp)
else()
  list(APPEND HITASK_SOLVER_SOURCES src/no_nlopt.cpp)
endif()
if(HITASK_WITH_SUITESPARSE_ENABLED)
  list(APPEND HITASK_SOLVER_SOURCES src/sparse_ldl_ip_solver.cpp src/sparse_ldl_ip_kkt.cpp
    src/sparse_ldl_ip_pattern.cpp src/sparse_ldl_ip_polish.cpp)
else()
  list(APPEND HITASK_SOLVER_SOURCES src/no_suitesparse.cpp)
endif()

hitask_add_module(NAME solvers
  SOURCES ${HITASK_SOLVER_SOURCES}
  PUBLIC_DEPS hitask::core)

# --- Ipopt and NLopt: linked PRIVATE, never in public headers ---
if(HITASK_WITH_IPOPT_ENABLED)
  target_link_libraries(hitask_solvers PRIVATE PkgConfig::HITASK_IPOPT)
endif()
if(HITASK_WITH_NLOPT_ENABLED)
  target_link_libraries(hitask_solvers PRIVATE NLopt::nlopt)
  target_include_directories(hitask_solvers SYSTEM PRIVATE ${HITASK_NLOPT_HPP_DIR})
endif()
if(HITASK_WITH_SUITESPARSE_ENABLED)
  target_include_directories(hitask_solvers SYSTEM PRIVATE ${HITASK_SUITESPARSE_INCLUDE_DIR})
  target_link_libraries(hitask_solvers PRIVATE ${HITASK_LDL_LIBRARY} ${HITASK_AMD_LIBRARY}
    ${HITASK_SUITESPARSECONFIG_LIBRARY})
endif()
# For the licence test (tests/solvers/suitesparse_licence.cmake).
set(HITASK_WITH_SUITESPARSE_ENABLED ${HITASK_WITH_SUITESPARSE_ENABLED} PARENT_SCOPE)
if(NOT BUILD_SHARED_LIBS)
  # A static hitask_solvers carries its private libraries into consumers' link lines.
  if(HITASK_WITH_IPOPT_ENABLED)
    string(APPEND HITASK_CONFIG_DEPENDENCIES "\nfind_dependency(PkgConfig)\n"
      "pkg_check_modules(HITASK_IPOPT REQUIRED IMPORTED_TARGET ipopt)")
  endif()
  if(HITASK_WITH_NLOPT_ENABLED)
    string(APPEND HITASK_CONFIG_DEPENDENCIES "\nfind_dependency(NLopt CONFIG)")
  endif()
  # SuiteSparse's libraries are linked by full path, which a static hitask_solvers passes on.
  set(HITASK_CONFIG_DEPENDENCIES "${HITASK_CONFIG_DEPENDENCIES}" PARENT_SCOPE)
endif()
