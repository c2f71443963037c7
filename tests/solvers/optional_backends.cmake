# Tests of the optional backends (Ipopt, NLopt, SuiteSparse) and of the registry; built in every
# configuration, the backend tests skip themselves when their backend is not compiled in.
hitask_add_test(hitask_optional_backend_tests
  SOURCES ipopt_backend_test.cpp nlopt_backend_test.cpp registry_backends_test.cpp
    sparse_ldl_ip_test.cpp
  LIBS hitask_qp_catalogue hitask::solvers hitask::core)
if(TARGET hitask)
  target_compile_definitions(hitask_optional_backend_tests PRIVATE
    HITASK_CLI_PATH="$<TARGET_FILE:hitask>")
  add_dependencies(hitask_optional_backend_tests hitask)
endif()

# The sparse backend's licence: libhitask_solvers links LDL and AMD, never CHOLMOD, UMFPACK or
# SPQR (docs/backends.md, "sparse_ldl_ip").
if(HITASK_WITH_SUITESPARSE_ENABLED)
  add_test(NAME hitask_optional_suitesparse_licence
    COMMAND ${CMAKE_COMMAND} -DLIBRARY=$<TARGET_FILE:hitask_solvers>
      -P ${CMAKE_CURRENT_SOURCE_DIR}/suitesparse_licence.cmake)
endif()
