# hitask::robots: serial-chain robot models loaded from URDF (urdfdom) with kinematics and
# dynamics from Orocos KDL, plus the built-in LBR IV and LBR iiwa 14 descriptions.
find_package(PkgConfig REQUIRED)
# Debian ships pkg-config files (no CMake package) for urdfdom and console_bridge, and a KDL CMake
# config without an imported target, so pkg-config provides all three.
pkg_check_modules(HITASK_URDFDOM REQUIRED IMPORTED_TARGET urdfdom console_bridge)
pkg_check_modules(HITASK_KDL REQUIRED IMPORTED_TARGET orocos-kdl)

# The built-in URDFs are compiled into the library so that a built-in name works from the build
# tree, the install tree and any working directory. Editing a .urdf re-runs CMake.
set(HITASK_BUILTIN_ROBOTS lbr4 iiwa14)
set(HITASK_BUILTIN_ENTRIES "")
foreach(robot IN LISTS HITASK_BUILTIN_ROBOTS)
  set(urdf_file ${CMAKE_CURRENT_SOURCE_DIR}/data/${robot}.urdf)
  file(READ ${urdf_file} urdf_text)
  string(FIND "${urdf_text}" ")hitask_urdf\"" clash)
  if(NOT clash EQUAL -1)
    message(FATAL_ERROR "${urdf_file} contains the raw-string delimiter )hitask_urdf\"")
  endif()
  string(APPEND HITASK_BUILTIN_ENTRIES
    "    {\"${robot}\", R\"hitask_urdf(${urdf_text})hitask_urdf\"},\n")
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${urdf_file})
endforeach()
configure_file(src/builtin_urdf.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/builtin_urdf.cpp @ONLY)

hitask_add_module(NAME robots
  SOURCES
    src/environment.cpp
    src/kdl_robot.cpp
    src/simulator.cpp
    src/urdf_chain.cpp
    ${CMAKE_CURRENT_BINARY_DIR}/builtin_urdf.cpp
  PUBLIC_DEPS hitask::core
  PRIVATE_DEPS PkgConfig::HITASK_URDFDOM PkgConfig::HITASK_KDL)

install(DIRECTORY data/ DESTINATION ${CMAKE_INSTALL_DATADIR}/hitask/robots FILES_MATCHING PATTERN "*.urdf")

if(NOT BUILD_SHARED_LIBS)
  # A static hitask_robots carries urdfdom, console_bridge and KDL into consumers' link lines.
  string(APPEND HITASK_CONFIG_DEPENDENCIES "\nfind_dependency(PkgConfig)\n"
    "pkg_check_modules(HITASK_URDFDOM REQUIRED IMPORTED_TARGET urdfdom console_bridge)\n"
    "pkg_check_modules(HITASK_KDL REQUIRED IMPORTED_TARGET orocos-kdl)")
  set(HITASK_CONFIG_DEPENDENCIES "${HITASK_CONFIG_DEPENDENCIES}" PARENT_SCOPE)
endif()
