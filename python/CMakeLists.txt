# The biomorph Python package: the extension module biomorph._biomorph (pybind11, src/) and the
# pure-Python modules (biomorph/). The build tree holds the importable package in
# ${CMAKE_BINARY_DIR}/python (scripts/setup.sh puts it on the .venv's path; the tests import it
# from there); `pip install .` (scikit-build-core, pyproject.toml) installs the component
# "python": the package with the extension and biomorph's shared libraries next to it.
execute_process(COMMAND "${BIOMORPH_PYTHON}" -m pybind11 --cmakedir
                OUTPUT_VARIABLE pybind11_DIR RESULT_VARIABLE status ERROR_QUIET OUTPUT_STRIP_TRAILING_WHITESPACE)
if(NOT status EQUAL 0)
  message(FATAL_ERROR "${BIOMORPH_PYTHON} has no pybind11 for the Python package: run scripts/setup.sh "
                      "(pip install -r requirements.txt), or configure with -DBIOMORPH_BUILD_PYTHON=OFF")
endif()
set(Python_EXECUTABLE "${BIOMORPH_PYTHON}")
find_package(Python COMPONENTS Interpreter Development.Module REQUIRED)
find_package(pybind11 CONFIG REQUIRED)

set(BIOMORPH_PYTHON_PACKAGE_DIR ${CMAKE_BINARY_DIR}/python/biomorph CACHE INTERNAL "")

pybind11_add_module(biomorph_python MODULE
  src/module.cc src/mujoco_objects.cc src/plant_bindings.cc src/controller_bindings.cc src/surface_bindings.cc)
set_target_properties(biomorph_python PROPERTIES OUTPUT_NAME _biomorph
                      LIBRARY_OUTPUT_DIRECTORY ${BIOMORPH_PYTHON_PACKAGE_DIR})
target_include_directories(biomorph_python PRIVATE ${BIOMORPH_SOURCE_ROOT})
target_link_libraries(biomorph_python PRIVATE biomorph_controller biomorph_plugin)

# The pure-Python files, copied into the build tree's package at build time.
file(GLOB python_files CONFIGURE_DEPENDS RELATIVE ${CMAKE_CURRENT_SOURCE_DIR}/biomorph
     biomorph/*.py biomorph/*.pyi biomorph/py.typed)
set(copied)
foreach(name ${python_files})
  add_custom_command(OUTPUT ${BIOMORPH_PYTHON_PACKAGE_DIR}/${name}
                     COMMAND ${CMAKE_COMMAND} -E copy_if_different ${CMAKE_CURRENT_SOURCE_DIR}/biomorph/${name}
                             ${BIOMORPH_PYTHON_PACKAGE_DIR}/${name}
                     DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/biomorph/${name})
  list(APPEND copied ${BIOMORPH_PYTHON_PACKAGE_DIR}/${name})
endforeach()
add_custom_target(biomorph_python_files ALL DEPENDS ${copied})
add_dependencies(biomorph_python biomorph_python_files)
file(WRITE ${BIOMORPH_PYTHON_PACKAGE_DIR}/_build_info.py
     "# Written by CMake (python/CMakeLists.txt): what this build of biomorph was made with.\n"
     "VERSION = \"${PROJECT_VERSION}\"\nMUJOCO_VERSION = \"${BIOMORPH_MUJOCO_VERSION}\"\n")

if(SKBUILD)  # pip install .: the wheel's biomorph/ holds the extension and the libraries it loads
  # A wheel has no symbolic links: one file per library, named as its soname.
  set_property(TARGET biomorph_plugin biomorph_controller PROPERTY VERSION)
  set_property(TARGET biomorph_plugin biomorph_controller PROPERTY SOVERSION)
  install(TARGETS biomorph_python biomorph_plugin biomorph_controller
          LIBRARY DESTINATION biomorph COMPONENT python)
  install(FILES ${BIOMORPH_PYTHON_PACKAGE_DIR}/_build_info.py DESTINATION biomorph COMPONENT python)
endif()
