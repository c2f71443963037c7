hitask_add_test(hitask_core_tests
  SOURCES qp_problem_test.cpp qp_check_test.cpp qp_sparse_form_test.cpp
  LIBS hitask::core)
hitask_add_test(hitask_joint_limit_shaping_tests
  SOURCES joint_limit_shaping_test.cpp
  LIBS hitask::core)
hitask_add_test(hitask_impedance_tests
  SOURCES impedance_test.cpp
  LIBS hitask::core)
hitask_add_test(hitask_resolver_tests
  SOURCES resolver_test.cpp resolver_properties_test.cpp resolver_equality_slacks_test.cpp
    conflict_diagnosis_test.cpp level_backends_test.cpp
  LIBS hitask::core hitask::solvers)
