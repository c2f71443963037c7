find_package(CLI11 REQUIRED)

add_executable(hitask
  src/main.cpp
  src/robot_command.cpp
  src/solvers_command.cpp)
target_include_directories(hitask PRIVATE src)
target_link_libraries(hitask PRIVATE hitask::core hitask::solvers hitask::robots CLI11::CLI11 hitask_build_flags)
install(TARGETS hitask RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
