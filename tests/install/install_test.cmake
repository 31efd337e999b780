# Installs the build into a fresh prefix, then checks what a user of the installed package sees:
# the installed `biomorph` runs (install RPATH) and says which MuJoCo it was built for, and a project
# of one's own (consumer/) finds the package, builds against it and holds the ball with it, compiled
# for the default instruction set and (on x86-64) for AVX.
#   cmake -DBUILD_DIR=... -DSOURCE_DIR=... -DWORK_DIR=... -DMUJOCO_VERSION=... -DEIGEN_ALIGN=... -P install_test.cmake
# EIGEN_ALIGN: the library's Eigen alignment in bytes, which the project must see as well.
file(REMOVE_RECURSE "${WORK_DIR}")
set(prefix "${WORK_DIR}/prefix")

function(run)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE status OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT status EQUAL 0)
    message(FATAL_ERROR "failed (${status}): ${ARGN}\n${out}\n${err}")
  endif()
  set(output "${out}" PARENT_SCOPE)
endfunction()

run(${CMAKE_COMMAND} --install "${BUILD_DIR}" --prefix "${prefix}")
# Without LD_LIBRARY_PATH: the programs find biomorph's and MuJoCo's libraries by their RPATH.
run(${CMAKE_COMMAND} -E env --unset=LD_LIBRARY_PATH "${prefix}/bin/biomorph" --version)
message(STATUS "${output}")
if(NOT output MATCHES "built for MuJoCo ${MUJOCO_VERSION} \\(running libmujoco ${MUJOCO_VERSION}\\)")
  message(FATAL_ERROR "the installed biomorph does not say it was built for MuJoCo ${MUJOCO_VERSION}: ${output}")
endif()
# The consumer project built in WORK_DIR/<folder> with the extra configure arguments given after
# `what`, run for 0.3 s: it must hold the ball and see the library's Eigen alignment.
function(build_and_run_consumer folder what)
  run(${CMAKE_COMMAND} -S "${SOURCE_DIR}/tests/install/consumer" -B "${WORK_DIR}/${folder}"
      -DCMAKE_BUILD_TYPE=Release "-DCMAKE_PREFIX_PATH=${prefix}" ${ARGN})
  run(${CMAKE_COMMAND} --build "${WORK_DIR}/${folder}" -j2)
  run(${CMAKE_COMMAND} -E env --unset=LD_LIBRARY_PATH "${WORK_DIR}/${folder}/hold_the_ball"
      "${prefix}/share/biomorph/models/hand3.xml" 0.3)
  message(STATUS "${what}: ${output}")
  if(NOT output MATCHES "Eigen alignment ${EIGEN_ALIGN} bytes")
    message(FATAL_ERROR "the project ${what} does not see the library's Eigen alignment (${EIGEN_ALIGN} bytes): ${output}")
  endif()
endfunction()
build_and_run_consumer(consumer "compiled for the default instruction set")
# The same project compiled for AVX itself, where Eigen's own default alignment would be 32 bytes
# against the library's 16: the package's interface fixes it at biomorph's (CMakeLists.txt,
# BIOMORPH_EIGEN_DEFINITIONS), so the two agree on every layout.
cmake_host_system_information(RESULT platform QUERY OS_PLATFORM)
if(platform MATCHES "^(x86_64|AMD64|amd64)$")
  build_and_run_consumer(consumer_avx "compiled for AVX" -DCMAKE_CXX_FLAGS=-mavx)
endif()
