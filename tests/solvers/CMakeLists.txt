# The QP catalogue runs against every backend compiled into this build; the active_set tests
# cover the in-house solver's own guarantees.
add_library(hitask_qp_catalogue STATIC qp_catalogue.cpp qp_hard_problems.cpp qp_workcell.cpp)
target_include_directories(hitask_qp_catalogue PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(hitask_qp_catalogue PUBLIC hitask::solvers PRIVATE hitask_build_flags)

hitask_add_test(hitask_qp_catalogue_tests
  SOURCES qp_catalogue_test.cpp
  LIBS hitask_qp_catalogue hitask::solvers)

hitask_add_test(hitask_qp_hard_problems_tests
  SOURCES qp_hard_problems_test.cpp
  LIBS hitask_qp_catalogue hitask::solvers)

hitask_add_test(hitask_active_set_tests
  SOURCES active_set_solver_test.cpp active_set_allocation_test.cpp active_set_cycling_test.cpp
    active_set_elimination_test.cpp active_set_sparse_rows_test.cpp
    block_splitting_test.cpp
  LIBS hitask_qp_catalogue hitask::solvers)
include(${CMAKE_CURRENT_SOURCE_DIR}/optional_backends.cmake)
find_package(nlohmann_json REQUIRED)
hitask_add_test(hitask_active_set_cascade_tests SOURCES active_set_cascade_test.cpp
  LIBS hitask::solvers nlohmann_json::nlohmann_json)
target_compile_definitions(hitask_active_set_cascade_tests PRIVATE HITASK_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
