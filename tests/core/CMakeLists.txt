hitask_add_test(hitask_core_tests
  SOURCES qp_problem_test.cpp qp_check_test.cpp
  LIBS hitask::core)
