# Robustness: fuzz-target bodies over their corpora and committed crash inputs, fault injection
# in the simulator and the resolver, and a soak run (short here; hitask_soak runs the full one).
set(HITASK_FUZZ_DIR ${PROJECT_SOURCE_DIR}/fuzz)
set(fuzz_sources ${HITASK_FUZZ_DIR}/fuzz_check.cpp ${HITASK_FUZZ_DIR}/qp_solver_target.cpp
  ${HITASK_FUZZ_DIR}/task_stack_target.cpp)
set(fuzz_libs hitask::core hitask::solvers hitask::robots hitask::tasks)
set(fuzz_defs HITASK_FUZZ_CORPUS_DIR="${HITASK_FUZZ_DIR}/corpus"
  HITASK_ROBUSTNESS_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")
if(TARGET hitask_app AND EXISTS ${PROJECT_SOURCE_DIR}/apps/src/qp_replay.hpp)
  list(APPEND fuzz_sources ${HITASK_FUZZ_DIR}/qp_replay_target.cpp)
  list(APPEND fuzz_libs hitask_app)
  list(APPEND fuzz_defs HITASK_HAVE_QP_REPLAY=1)
endif()
hitask_add_test(hitask_fuzz_corpus_tests
  SOURCES fuzz_corpus_test.cpp solver_regression_test.cpp ${fuzz_sources}
  LIBS ${fuzz_libs})
target_include_directories(hitask_fuzz_corpus_tests PRIVATE ${HITASK_FUZZ_DIR})
target_compile_definitions(hitask_fuzz_corpus_tests PRIVATE ${fuzz_defs})

set(robustness_defs HITASK_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
hitask_add_test(hitask_fault_injection_tests
  SOURCES fault_injection_test.cpp
  LIBS hitask::core hitask::solvers hitask::robots hitask::tasks)
target_compile_definitions(hitask_fault_injection_tests PRIVATE ${robustness_defs})

add_library(hitask_soak_run STATIC soak.cpp)
target_include_directories(hitask_soak_run PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}
  ${PROJECT_SOURCE_DIR}/tests/support)
target_link_libraries(hitask_soak_run PUBLIC hitask::core hitask::solvers hitask::robots
  hitask::tasks PRIVATE hitask_build_flags)
target_compile_definitions(hitask_soak_run PUBLIC ${robustness_defs})
hitask_add_test(hitask_soak_tests SOURCES soak_test.cpp LIBS hitask_soak_run)

# The full soak: hitask_soak --cycles 1000000 (docs/robustness.md).
add_executable(hitask_soak soak_main.cpp)
target_link_libraries(hitask_soak PRIVATE hitask_soak_run hitask_test_support hitask_build_flags)
