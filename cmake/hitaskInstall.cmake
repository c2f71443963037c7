# Installs the libraries, public headers and a CMake package so that consumers can write
#   find_package(hitask CONFIG REQUIRED)
#   target_link_libraries(app PRIVATE hitask::core hitask::solvers)
include(CMakePackageConfigHelpers)

get_property(HITASK_INSTALL_TARGETS GLOBAL PROPERTY HITASK_INSTALL_TARGETS)
install(TARGETS ${HITASK_INSTALL_TARGETS}
  EXPORT hitaskTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT hitaskTargets NAMESPACE hitask:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/hitask)

configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/hitaskConfig.cmake.in
  ${PROJECT_BINARY_DIR}/hitaskConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/hitask)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/hitaskConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/hitaskConfig.cmake ${PROJECT_BINARY_DIR}/hitaskConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/hitask)
