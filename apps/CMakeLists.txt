find_package(CLI11 REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json REQUIRED)

# Everything of the command-line tool but main(), so the scenario tests can run experiments.
add_library(hitask_app STATIC
  src/conflict_log.cpp
  src/csv_table.cpp
  src/level_origins.cpp
  src/experiment.cpp
  src/explain.cpp
  src/plots.cpp
  src/progress.cpp
  src/qp_recorder.cpp
  src/qp_replay.cpp
  src/run_report.cpp
  src/setup_checks.cpp
  src/simulation_section.cpp
  src/summary_json.cpp)
target_include_directories(hitask_app PUBLIC src)
target_link_libraries(hitask_app
  PUBLIC hitask::core hitask::solvers hitask::robots hitask::tasks
  PRIVATE yaml-cpp nlohmann_json::nlohmann_json hitask_build_flags)

add_executable(hitask
  src/main.cpp
  src/replay_command.cpp
  src/robot_command.cpp
  src/run_command.cpp
  src/solvers_command.cpp)
target_link_libraries(hitask PRIVATE hitask_app CLI11::CLI11 hitask_build_flags)
# `hitask --version` prints the version of project() in the top-level CMakeLists.txt.
target_compile_definitions(hitask PRIVATE HITASK_VERSION="${PROJECT_VERSION}")
install(TARGETS hitask RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
