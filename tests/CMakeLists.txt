find_package(GTest REQUIRED)
include(GoogleTest)
# The precompiled headers every test reuses (biomorph_add_test): GoogleTest, Eigen, MuJoCo.
add_executable(biomorph_test_pch test_pch.cc)
target_link_libraries(biomorph_test_pch PRIVATE Eigen3::Eigen mujoco::mujoco GTest::gtest)
target_precompile_headers(biomorph_test_pch PRIVATE <gtest/gtest.h> <Eigen/Dense> <Eigen/Geometry>
                          <mujoco/mujoco.h> <algorithm> <cmath> <memory> <string> <vector>)
# One folder per part of the project; each has its own CMakeLists.txt. BIOMORPH_TEST_FOLDERS limits
# the build to some of them (a semicolon list, e.g. "control;dynamics"; empty: all).
set(BIOMORPH_TEST_FOLDERS "" CACHE STRING "Test folders to build (empty: all)")
file(GLOB children RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/*)
list(SORT children)
foreach(child ${children})
  if(BIOMORPH_TEST_FOLDERS AND NOT child IN_LIST BIOMORPH_TEST_FOLDERS)
    continue()
  endif()
  if(IS_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/${child} AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${child}/CMakeLists.txt)
    add_subdirectory(${child})
  endif()
endforeach()

# `cmake --build build --target unit_tests` builds only the executables labelled unit.
get_property(unit_tests GLOBAL PROPERTY BIOMORPH_TESTS_unit)
add_custom_target(unit_tests DEPENDS ${unit_tests})
# `--target asan_tests`: the executables labelled asan, which CI runs again under ASan + UBSan +
# LeakSanitizer: the plugin's lifecycle, state, threads and load errors, the controller settings
# and pipelined worker, the command line's error paths.
get_property(asan_tests GLOBAL PROPERTY BIOMORPH_TESTS_asan)
add_custom_target(asan_tests DEPENDS ${asan_tests})
