hitask_add_test(hitask_app_tests
  SOURCES scenario_test.cpp simulation_section_test.cpp readme_example_test.cpp replay_test.cpp
          task_levels_run_test.cpp
  LIBS hitask_app)
target_compile_definitions(hitask_app_tests PRIVATE HITASK_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
