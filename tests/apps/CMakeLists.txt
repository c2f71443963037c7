find_package(nlohmann_json REQUIRED)

hitask_add_test(hitask_app_tests
  SOURCES scenario_test.cpp simulation_section_test.cpp readme_example_test.cpp replay_test.cpp
          task_levels_run_test.cpp setup_checks_test.cpp conflict_run_test.cpp
          joint_units_run_test.cpp tree_run_test.cpp dual_arm_carry_test.cpp
  LIBS hitask_app nlohmann_json::nlohmann_json)
target_compile_definitions(hitask_app_tests PRIVATE HITASK_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# The real `hitask` executable on bad input: exit codes and messages.
if(TARGET hitask)
  hitask_add_test(hitask_cli_tests SOURCES cli_test.cpp)
  target_compile_definitions(hitask_cli_tests PRIVATE HITASK_CLI="$<TARGET_FILE:hitask>"
    HITASK_EXPECTED_VERSION="${PROJECT_VERSION}"
    HITASK_VIEW_AVAILABLE=$<BOOL:${HITASK_VIEW_AVAILABLE}>)
  add_dependencies(hitask_cli_tests hitask)
endif()

find_package(nlohmann_json REQUIRED)
# view.html: self-contained, holds the data, small enough; a URDF's primitives reach the page.
hitask_add_test(hitask_view_tests SOURCES view_page_test.cpp
  LIBS hitask_app nlohmann_json::nlohmann_json)
target_compile_definitions(hitask_view_tests PRIVATE HITASK_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# The page in a real browser (headless Chromium with software WebGL): the robot is drawn and
# moves with the time; no console errors. Skipped (exit code 77) where chromium is missing.
# Debian's interpreter, which has the python3-numpy and python3-matplotlib that install-deps.sh
# installs (an interpreter first on PATH, e.g. pyenv's, may lack them and the test would skip).
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python interpreter for the hitask module")
endif()
find_package(Python3 COMPONENTS Interpreter QUIET)
if(TARGET hitask AND HITASK_VIEW_AVAILABLE AND Python3_Interpreter_FOUND)
  add_test(NAME ViewPage.InHeadlessChromium
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/view_browser_test.py
            --hitask $<TARGET_FILE:hitask>
            --scenario ${PROJECT_SOURCE_DIR}/scenarios/table2_point_to_point.yaml
            --work ${CMAKE_CURRENT_BINARY_DIR}/view_browser_test)
  set_tests_properties(ViewPage.InHeadlessChromium PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300)
endif()
