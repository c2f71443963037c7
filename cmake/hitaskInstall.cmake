# Installs the libraries, public headers and a CMake package so that consumers can write
#   find_package(hitask CONFIG REQUIRED)
#   target_link_libraries(app PRIVATE hitask::core hitask::solvers)
# The libraries are shared by default (BUILD_SHARED_LIBS). Public headers use no third-party
# type but Eigen's, so the package only needs Eigen3; a static build also carries the private
# libraries of each module into the consumer's link line, and the package then finds them too.
include(CMakePackageConfigHelpers)

get_property(HITASK_INSTALL_TARGETS GLOBAL PROPERTY HITASK_INSTALL_TARGETS)
foreach(target IN LISTS HITASK_INSTALL_TARGETS)
  # Installed libraries find each other (e.g. hitask_solvers -> hitask_core) next to themselves.
  set_target_properties(${target} PROPERTIES INSTALL_RPATH "$ORIGIN")
endforeach()

install(TARGETS ${HITASK_INSTALL_TARGETS}
  EXPORT hitaskTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT hitaskTargets NAMESPACE hitask:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/hitask)

# Private dependencies a static consumer must resolve (the solvers module appends its own
# optional backends to HITASK_CONFIG_DEPENDENCIES).
if(NOT BUILD_SHARED_LIBS)
  if(TARGET hitask_robots)
    string(APPEND HITASK_CONFIG_DEPENDENCIES "\nfind_dependency(PkgConfig)\n"
      "pkg_check_modules(HITASK_URDFDOM REQUIRED IMPORTED_TARGET urdfdom console_bridge)\n"
      "pkg_check_modules(HITASK_KDL REQUIRED IMPORTED_TARGET orocos-kdl)")
  endif()
  if(TARGET hitask_tasks)
    string(APPEND HITASK_CONFIG_DEPENDENCIES "\nfind_dependency(yaml-cpp)")
  endif()
endif()

# The modules this build installs, as package components: find_package(hitask COMPONENTS robots).
set(HITASK_COMPONENTS "")
foreach(target IN LISTS HITASK_INSTALL_TARGETS)
  string(REGEX REPLACE "^hitask_" "" component "${target}")
  list(APPEND HITASK_COMPONENTS ${component})
endforeach()

configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/hitaskConfig.cmake.in
  ${PROJECT_BINARY_DIR}/hitaskConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/hitask)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/hitaskConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/hitaskConfig.cmake ${PROJECT_BINARY_DIR}/hitaskConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/hitask)
