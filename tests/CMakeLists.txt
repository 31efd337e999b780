find_package(GTest REQUIRED)
include(GoogleTest)
# One folder per part of the project; each has its own CMakeLists.txt.
file(GLOB children RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/*)
list(SORT children)
foreach(child ${children})
  if(IS_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/${child} AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${child}/CMakeLists.txt)
    add_subdirectory(${child})
  endif()
endforeach()

# `cmake --build build --target unit_tests` builds only the executables labelled unit (CI's
# sanitizer build uses it).
get_property(unit_tests GLOBAL PROPERTY BIOMORPH_TESTS_unit)
add_custom_target(unit_tests DEPENDS ${unit_tests})
