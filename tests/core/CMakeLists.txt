hitask_add_test(hitask_core_tests
  SOURCES qp_problem_test.cpp qp_check_test.cpp
  LIBS hitask::core)
hitask_add_test(hitask_impedance_tests
  SOURCES impedance_test.cpp
  LIBS hitask::core)
