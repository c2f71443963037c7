find_package(nlohmann_json REQUIRED)

hitask_add_test(hitask_app_tests
  SOURCES scenario_test.cpp simulation_section_test.cpp readme_example_test.cpp replay_test.cpp
          task_levels_run_test.cpp setup_checks_test.cpp conflict_run_test.cpp
  LIBS hitask_app nlohmann_json::nlohmann_json)
target_compile_definitions(hitask_app_tests PRIVATE HITASK_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# The real `hitask` executable on bad input: exit codes and messages.
if(TARGET hitask)
  hitask_add_test(hitask_cli_tests SOURCES cli_test.cpp)
  target_compile_definitions(hitask_cli_tests PRIVATE HITASK_CLI="$<TARGET_FILE:hitask>"
    HITASK_EXPECTED_VERSION="${PROJECT_VERSION}")
  add_dependencies(hitask_cli_tests hitask)
endif()
