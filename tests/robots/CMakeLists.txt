hitask_add_test(hitask_robots_tests
  SOURCES kdl_robot_test.cpp dynamics_test.cpp frames_test.cpp urdf_errors_test.cpp
    simulator_test.cpp
  LIBS hitask::robots)
target_compile_definitions(hitask_robots_tests PRIVATE HITASK_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
