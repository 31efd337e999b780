cmake_minimum_required(VERSION 3.25)
project(biomorph VERSION 0.2.0 LANGUAGES C CXX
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
option(BIOMORPH_BUILD_PYTHON "Build the biomorph Python package (pybind11 from BIOMORPH_PYTHON)" ON)
# Unity build: each target compiles as a few large translation units (a clean build in ~60% of
# the time: Eigen, GoogleTest and MuJoCo are parsed once per chunk instead of once per file).
option(BIOMORPH_UNITY_BUILD "Compile each target as a few combined translation units" ON)
set(CMAKE_UNITY_BUILD ${BIOMORPH_UNITY_BUILD})
option(BIOMORPH_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(BIOMORPH_BUILD_FUZZERS "Build the libFuzzer targets (clang; tests/fuzz)" OFF)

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

# biomorph_add_test(<name> SOURCES ... LINK ... LABELS ... [NO_PCH])
# NO_PCH: a test compiled with settings that change what the common headers mean (e.g. Eigen's
# allocation check) parses them itself.
function(biomorph_add_test name)
  cmake_parse_arguments(T "NO_PCH" "" "SOURCES;LINK;LABELS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LINK} Eigen3::Eigen GTest::gtest GTest::gtest_main)
  if(NOT T_NO_PCH)
    target_precompile_headers(${name} REUSE_FROM biomorph_test_pch)
  endif()
  target_compile_definitions(${name} PRIVATE BIOMORPH_MODEL_DIR="${BIOMORPH_MODEL_DIR}")
  # Several labels become one, joined by "_" ("unit;asan" -> unit_asan): GoogleTest's discovery
  # writes a list as separate properties, and `ctest -L` matches a regular expression, so -L unit
  # and -L asan both find unit_asan.
  string(REPLACE ";" "_" label "${T_LABELS}")
  gtest_discover_tests(${name} PROPERTIES LABELS "${label}" DISCOVERY_TIMEOUT 60 DISCOVERY_MODE PRE_TEST)
  foreach(label ${T_LABELS})
    set_property(GLOBAL APPEND PROPERTY BIOMORPH_TESTS_${label} ${name})
  endforeach()
endfunction()


find_package(Eigen3 3.4 REQUIRED NO_MODULE)

# MuJoCo: the wheel pinned in requirements.txt, found through the project's virtual environment
# (scripts/setup.sh makes it) or given directly as BIOMORPH_MUJOCO_DIR (the wheel's mujoco folder).
include(${CMAKE_CURRENT_SOURCE_DIR}/cmake/BiomorphMuJoCo.cmake)
file(STRINGS ${CMAKE_CURRENT_SOURCE_DIR}/requirements.txt BIOMORPH_MUJOCO_PIN REGEX "^mujoco==")
string(REGEX REPLACE "^mujoco==([0-9]+\\.[0-9]+\\.[0-9]+).*" "\\1" BIOMORPH_MUJOCO_VERSION "${BIOMORPH_MUJOCO_PIN}")
# pip install . (scikit-build-core sets SKBUILD): the Python that builds the wheel.
if(SKBUILD)
  set(default_python "${Python_EXECUTABLE}")
else()
  set(default_python "${CMAKE_CURRENT_SOURCE_DIR}/.venv/bin/python")
endif()
set(BIOMORPH_PYTHON "${default_python}" CACHE FILEPATH
    "Python whose mujoco package provides MuJoCo's headers and library (and pybind11, for the Python package)")
set(BIOMORPH_MUJOCO_DIR "" CACHE PATH "The mujoco package folder of the wheel (default: asked of BIOMORPH_PYTHON)")
if(NOT BIOMORPH_MUJOCO_DIR)
  biomorph_find_mujoco_wheel("${BIOMORPH_PYTHON}" "${BIOMORPH_MUJOCO_VERSION}" found_mujoco_dir)
  set(BIOMORPH_MUJOCO_DIR "${found_mujoco_dir}" CACHE PATH
      "The mujoco package folder of the wheel (default: asked of BIOMORPH_PYTHON)" FORCE)
endif()
biomorph_import_mujoco("${BIOMORPH_MUJOCO_DIR}" "${BIOMORPH_MUJOCO_VERSION}")
message(STATUS "MuJoCo ${BIOMORPH_MUJOCO_VERSION} from ${BIOMORPH_MUJOCO_DIR}")

# Installed programs and libraries find biomorph's libraries next to them and MuJoCo's in the wheel;
# in biomorph's own wheel (pip install .) the libraries sit in site-packages/biomorph, next to
# site-packages/mujoco.
if(SKBUILD)
  set(CMAKE_INSTALL_RPATH "$ORIGIN;$ORIGIN/../mujoco")
else()
  set(CMAKE_INSTALL_RPATH "$ORIGIN;$ORIGIN/../${CMAKE_INSTALL_LIBDIR};${BIOMORPH_MUJOCO_DIR}")
endif()

add_compile_options(-Wall -Wextra)
# MuJoCo's wheel is AVX code throughout (no path without it), so a machine that runs biomorph has
# AVX: the build targets it too (Eigen's four-lane packets, the hand-written kernels' Double4,
# plugin/geometry/double2.h). Not AVX2 or FMA, which the wheel does not require; without FMA a
# multiply and an add round separately at every width, so the kernels' results do not depend on it.
option(BIOMORPH_AVX "Compile for AVX, the instruction set MuJoCo's x86-64 wheel requires" ON)
# Eigen's alignment is fixed at 16 bytes (EIGEN_MAX_ALIGN_BYTES, Eigen's documented switch for AVX
# code beside SSE code), whatever either side's instruction set: in every translation unit of this
# build, and through biomorph::core's interface (plugin/CMakeLists.txt) in every program that links
# biomorph. The layout of a class with a fixed-size Eigen member, and Eigen's heap blocks, are then
# the same on both sides of the library's interface (tests/install builds a program that links it
# with and without AVX and checks that each sees these 16 bytes).
set(BIOMORPH_EIGEN_DEFINITIONS EIGEN_MAX_ALIGN_BYTES=16)
add_compile_definitions(${BIOMORPH_EIGEN_DEFINITIONS})
if(BIOMORPH_AVX AND CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64|amd64)$")
  add_compile_options(-mavx)
  # GCC 12 reads Eigen's four-lane packet branch, which a run-time size below four never takes, as
  # a read past a fixed-size vector (a comma initializer "z << a, b" into a Vector4d, a Ref of a
  # Vector3d): a false positive at a dozen such sites. The sanitizer build (clang, CI) checks the
  # bounds for real.
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    add_compile_options(-Wno-array-bounds)
  endif()
endif()
if(BIOMORPH_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

if(BIOMORPH_BUILD_FUZZERS)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "BIOMORPH_BUILD_FUZZERS needs clang (libFuzzer): configure with CC=clang CXX=clang++")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link)  # coverage for the fuzzers, in every library
endif()

include(${CMAKE_CURRENT_SOURCE_DIR}/cmake/BiomorphPch.cmake)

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

if(BIOMORPH_BUILD_PYTHON)
  add_subdirectory(python)
endif()

if(BIOMORPH_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(BIOMORPH_BUILD_BENCH)
  add_subdirectory(bench)
endif()

# Exported package: find_package(biomorph) gives biomorph::core, biomorph::plugin, ... and the
# mujoco::mujoco of the wheel this build used (biomorph_MUJOCO_VERSION, biomorph_MUJOCO_DIR).
include(CMakePackageConfigHelpers)
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/biomorphConfig.cmake.in [=[
@PACKAGE_INIT@
include(CMakeFindDependencyMacro)
find_dependency(Eigen3 3.4 NO_MODULE)
find_dependency(Threads)
set(biomorph_MUJOCO_VERSION "@BIOMORPH_MUJOCO_VERSION@")
set(biomorph_MUJOCO_DIR "@BIOMORPH_MUJOCO_DIR@")
include("${CMAKE_CURRENT_LIST_DIR}/BiomorphMuJoCo.cmake")
biomorph_import_mujoco("${biomorph_MUJOCO_DIR}" "${biomorph_MUJOCO_VERSION}")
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
              ${CMAKE_CURRENT_SOURCE_DIR}/cmake/BiomorphMuJoCo.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/biomorph)
install(DIRECTORY models/ DESTINATION ${CMAKE_INSTALL_DATADIR}/biomorph/models)
