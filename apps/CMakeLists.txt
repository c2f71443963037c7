find_package(CLI11 REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json REQUIRED)

# view.html of `hitask run`: the page's own files (apps/view/) and three.js with its orbit controls
# (Debian's libjs-three, r111, non-module scripts) are compiled in as char arrays, so the page is
# one self-contained file. Without three.js the tool is built without the page (AUTO) or the
# configuration fails (ON).
set(HITASK_WITH_VIEW AUTO CACHE STRING "Write view.html in hitask run (AUTO, ON, OFF; needs three.js)")
set_property(CACHE HITASK_WITH_VIEW PROPERTY STRINGS AUTO ON OFF)
set(HITASK_THREE_JS_DIR /usr/share/javascript/three CACHE PATH
  "three.js folder with build/three.min.js and examples/js/controls/OrbitControls.js (libjs-three)")
set(view_dir ${CMAKE_CURRENT_SOURCE_DIR}/view)
set(view_assets page=${view_dir}/view.html style=${view_dir}/view.css script=${view_dir}/view.js)
set(view_empty "")
set(three_js ${HITASK_THREE_JS_DIR}/build/three.min.js)
set(orbit_controls_js ${HITASK_THREE_JS_DIR}/examples/js/controls/OrbitControls.js)
set(HITASK_VIEW_AVAILABLE OFF)
if(NOT HITASK_WITH_VIEW STREQUAL "OFF")
  if(EXISTS ${three_js} AND EXISTS ${orbit_controls_js})
    set(HITASK_VIEW_AVAILABLE ON)
    list(APPEND view_assets three=${three_js} orbit_controls=${orbit_controls_js})
  elseif(HITASK_WITH_VIEW STREQUAL "ON")
    message(FATAL_ERROR "HITASK_WITH_VIEW=ON, but ${three_js} or ${orbit_controls_js} is missing: "
      "install libjs-three (apt-get install libjs-three) or set HITASK_THREE_JS_DIR")
  else()
    message(STATUS "hitask view.html: off (no ${three_js}; install libjs-three)")
  endif()
endif()
if(NOT HITASK_VIEW_AVAILABLE)
  set(view_empty three orbit_controls)
endif()
if(HITASK_VIEW_AVAILABLE)
  message(STATUS "hitask view.html: on (${HITASK_THREE_JS_DIR})")
endif()
set(view_inputs "")
foreach(pair IN LISTS view_assets)
  string(REGEX REPLACE "^[^=]*=" "" path "${pair}")
  list(APPEND view_inputs ${path})
endforeach()
add_custom_command(
  OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/view_assets.cpp
  COMMAND ${CMAKE_COMMAND} -DOUTPUT=${CMAKE_CURRENT_BINARY_DIR}/view_assets.cpp
          "-DASSETS=${view_assets}" "-DEMPTY=${view_empty}" -DAVAILABLE=${HITASK_VIEW_AVAILABLE}
          -P ${view_dir}/embed_assets.cmake
  DEPENDS ${view_inputs} ${view_dir}/embed_assets.cmake
  COMMENT "Embedding the view.html assets"
  VERBATIM)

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
  src/qp_recording.cpp
  src/qp_replay.cpp
  src/run_report.cpp
  src/setup_checks.cpp
  src/stack_robot.cpp
  src/simulation_section.cpp
  src/summary_json.cpp
  src/view_page.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/view_assets.cpp)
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
# The tests skip what needs the page when it is off.
set(HITASK_VIEW_AVAILABLE ${HITASK_VIEW_AVAILABLE} PARENT_SCOPE)
