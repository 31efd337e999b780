# The installed package (label "install"): cmake --install into a temporary prefix, the installed
# program's RPATH and version, and find_package(biomorph) from another project.
if(NOT TARGET biomorph)  # the CLI is part of what gets installed
  return()
endif()
# The Eigen alignment the library is built with, which a program that links it must see too.
string(REGEX REPLACE ".*EIGEN_MAX_ALIGN_BYTES=([0-9]+).*" "\\1" eigen_align "${BIOMORPH_EIGEN_DEFINITIONS}")
add_test(NAME install.find_package_builds_and_runs
         COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${CMAKE_BINARY_DIR} -DSOURCE_DIR=${BIOMORPH_SOURCE_ROOT}
                 -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/work -DMUJOCO_VERSION=${BIOMORPH_MUJOCO_VERSION}
                 -DEIGEN_ALIGN=${eigen_align} -P ${CMAKE_CURRENT_SOURCE_DIR}/install_test.cmake)
set_tests_properties(install.find_package_builds_and_runs PROPERTIES LABELS install TIMEOUT 300)

# pip install . (the Python package's wheel build) into a temporary folder, imported from there.
if(TARGET biomorph_python)
  add_test(NAME install.pip_install_imports_and_runs
           COMMAND ${BIOMORPH_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/pip_install_test.py ${BIOMORPH_SOURCE_ROOT}
                   ${CMAKE_CURRENT_BINARY_DIR}/pip_work)
  set_tests_properties(install.pip_install_imports_and_runs PROPERTIES LABELS install TIMEOUT 900)
endif()
