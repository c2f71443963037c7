find_package(GTest REQUIRED)
include(GoogleTest)

# Linked into every test executable (an object library, so the allocator replacements always
# take effect).
add_library(hitask_test_support OBJECT support/allocation_counter.cpp)
target_include_directories(hitask_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_link_libraries(hitask_test_support PUBLIC Eigen3::Eigen PRIVATE hitask_build_flags)

# hitask_add_test(<name> SOURCES ... LIBS ...): one GoogleTest executable, tests discovered
# when ctest runs.
function(hitask_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} hitask_test_support GTest::gtest GTest::gtest_main
    hitask_build_flags)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/tests)
  gtest_discover_tests(${name} DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 60
    PROPERTIES TIMEOUT 600)
endfunction()

foreach(dir core solvers robots tasks apps robustness)
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt")
    add_subdirectory(${dir})
  endif()
endforeach()
