hitask_add_test(hitask_robots_tests
  SOURCES kdl_robot_test.cpp dynamics_test.cpp urdf_errors_test.cpp simulator_test.cpp
  LIBS hitask::robots)
