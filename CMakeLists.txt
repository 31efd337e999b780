cmake_minimum_required(VERSION 3.25)
project(biomorph VERSION 0.1.0 LANGUAGES C CXX
        DESCRIPTION "Biomorphic hands on MuJoCo: rolling virtual-spring contacts, elastic tendons, internal-force control")

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(BIOMORPH_BUILD_TESTS "Build the unit and scenario tests" ON)
option(BIOMORPH_BUILD_BENCH "Build the benchmarks" ON)
option(BIOMORPH_BUILD_RENDER "Build the OSMesa renderer and the command-line program" ON)
option(BIOMORPH_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)

include(GNUInstallDirs)

function(biomorph_install_headers)
  foreach(header ${ARGN})
    file(RELATIVE_PATH rel ${BIOMORPH_SOURCE_ROOT} ${CMAKE_CURRENT_SOURCE_DIR}/${header})
    get_filename_component(dir ${rel} DIRECTORY)
    install(FILES ${header} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/biomorph/${dir})
  endforeach()
endfunction()

function(biomorph_target_includes target)
  target_include_directories(${target} PUBLIC
    $<BUILD_INTERFACE:${BIOMORPH_SOURCE_ROOT}>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/biomorph>)
endfunction()

# biomorph_add_test(<name> SOURCES ... LINK ... LABELS ...)
function(biomorph_add_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LINK;LABELS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LINK} GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE BIOMORPH_MODEL_DIR="${BIOMORPH_MODEL_DIR}")
  gtest_discover_tests(${name} PROPERTIES LABELS "${T_LABELS}" DISCOVERY_TIMEOUT 60 DISCOVERY_MODE PRE_TEST)
  foreach(label ${T_LABELS})
    set_property(GLOBAL APPEND PROPERTY BIOMORPH_TESTS_${label} ${name})
  endforeach()
endfunction()


find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(mujoco 2.2 REQUIRED)
# Debian's mujocoTargets.cmake lists /usr/include/libqhull_r/ (from libqhull-dev, which
# libmujoco-dev does not depend on); CMake refuses a missing interface include directory, so keep
# only the directories that exist. The same file is installed for the exported package.
set(BIOMORPH_MUJOCO_FIX ${CMAKE_CURRENT_BINARY_DIR}/biomorphMujocoIncludes.cmake)
file(WRITE ${BIOMORPH_MUJOCO_FIX} [=[
get_target_property(_mujoco_includes mujoco::mujoco INTERFACE_INCLUDE_DIRECTORIES)
set(_mujoco_existing_includes "")
foreach(dir ${_mujoco_includes})
  if(EXISTS "${dir}")
    list(APPEND _mujoco_existing_includes "${dir}")
  endif()
endforeach()
set_property(TARGET mujoco::mujoco PROPERTY INTERFACE_INCLUDE_DIRECTORIES "${_mujoco_existing_includes}")
]=])
include(${BIOMORPH_MUJOCO_FIX})

add_compile_options(-Wall -Wextra)
if(BIOMORPH_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# Every target includes from the repository root: #include "plugin/geometry/se3.h".
set(BIOMORPH_SOURCE_ROOT ${CMAKE_CURRENT_SOURCE_DIR})
set(BIOMORPH_MODEL_DIR ${CMAKE_CURRENT_SOURCE_DIR}/models)

add_subdirectory(plugin)
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/controller/CMakeLists.txt)
  add_subdirectory(controller)
endif()
if(BIOMORPH_BUILD_RENDER AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/render/CMakeLists.txt)
  add_subdirectory(render)
endif()
if(BIOMORPH_BUILD_RENDER AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/cli/CMakeLists.txt)
  add_subdirectory(cli)
endif()

if(BIOMORPH_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(BIOMORPH_BUILD_BENCH)
  add_subdirectory(bench)
endif()

# Exported package: find_package(biomorph) gives biomorph::core, biomorph::plugin, ...
include(CMakePackageConfigHelpers)
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/biomorphConfig.cmake.in [=[
@PACKAGE_INIT@
include(CMakeFindDependencyMacro)
find_dependency(Eigen3 3.4 NO_MODULE)
find_dependency(mujoco 2.2)
include("${CMAKE_CURRENT_LIST_DIR}/biomorphMujocoIncludes.cmake")
include("${CMAKE_CURRENT_LIST_DIR}/biomorphTargets.cmake")
check_required_components(biomorph)
]=])
configure_package_config_file(${CMAKE_CURRENT_BINARY_DIR}/biomorphConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/biomorphConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/biomorph)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/biomorphConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(EXPORT biomorphTargets NAMESPACE biomorph::
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/biomorph)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/biomorphConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/biomorphConfigVersion.cmake
              ${BIOMORPH_MUJOCO_FIX}
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/biomorph)
install(DIRECTORY models/ DESTINATION ${CMAKE_INSTALL_DATADIR}/biomorph/models)
