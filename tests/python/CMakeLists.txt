# The Python package's tests (pytest, label "python"): one ctest test per file, each importing
# biomorph from the build tree's package (python/CMakeLists.txt).
if(NOT TARGET biomorph_python)
  return()
endif()
file(GLOB test_files CONFIGURE_DEPENDS RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} test_*.py)
foreach(file ${test_files})
  get_filename_component(stem ${file} NAME_WE)
  string(REGEX REPLACE "^test_" "python." name ${stem})
  add_test(NAME ${name}
           COMMAND ${BIOMORPH_PYTHON} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/${file}
           WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  set(environment "PYTHONPATH=${CMAKE_BINARY_DIR}/python" "BIOMORPH_MODEL_DIR=${BIOMORPH_MODEL_DIR}"
                  "MPLBACKEND=Agg" "BIOMORPH_SOURCE_DIR=${BIOMORPH_SOURCE_ROOT}")
  if(TARGET biomorph)
    list(APPEND environment "BIOMORPH_CLI=$<TARGET_FILE:biomorph>")
  endif()
  if(BIOMORPH_BUILD_BENCH)  # bench/ is added after tests/: the target exists at generation
    list(APPEND environment "BIOMORPH_BENCH_CONTROLLER=$<TARGET_FILE:bench_controller>")
  endif()
  set_tests_properties(${name} PROPERTIES LABELS python ENVIRONMENT "${environment}" TIMEOUT 600)
endforeach()
