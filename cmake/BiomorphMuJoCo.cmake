# MuJoCo from the Python Package Index's wheel: its package folder holds the C headers
# (include/mujoco/) and libmujoco.so.<full version> (the soname is the full version; there is no
# CMake config of its own). This module turns them into the IMPORTED target mujoco::mujoco.
#
# biomorph_find_mujoco_wheel(<python> <version> <out_dir>)
#   Asks <python> where its `mujoco` package lives (without importing it) and checks that it is
#   the pinned <version>; sets <out_dir> to the package folder. Fails with a message that says
#   how to set the environment up (scripts/setup.sh) when it is missing or another version.
# biomorph_import_mujoco(<dir> <version>)
#   Defines mujoco::mujoco from the package folder <dir> (used by the build and by the installed
#   biomorphConfig.cmake, which records the folder the project was built against).

function(biomorph_mujoco_header_version dir out)
  file(STRINGS "${dir}/include/mujoco/mujoco.h" line REGEX "^#define mjVERSION_HEADER [0-9]+")
  string(REGEX REPLACE "^#define mjVERSION_HEADER ([0-9]+).*" "\\1" number "${line}")
  set(${out} "${number}" PARENT_SCOPE)
endfunction()

# 4.1.0 -> 4001000, the encoding of mjVERSION_HEADER and mj_version().
function(biomorph_mujoco_version_number version out)
  string(REPLACE "." ";" parts "${version}")
  list(GET parts 0 major)
  list(GET parts 1 minor)
  list(GET parts 2 patch)
  math(EXPR number "${major} * 1000000 + ${minor} * 1000 + ${patch}")
  set(${out} "${number}" PARENT_SCOPE)
endfunction()

function(biomorph_import_mujoco dir version)
  if(TARGET mujoco::mujoco)
    return()
  endif()
  set(library "${dir}/libmujoco.so.${version}")
  if(NOT EXISTS "${library}" OR NOT EXISTS "${dir}/include/mujoco/mujoco.h")
    message(FATAL_ERROR "MuJoCo ${version}: no ${library} and include/mujoco/mujoco.h in ${dir} "
                        "(run scripts/setup.sh, or set BIOMORPH_MUJOCO_DIR to the wheel's mujoco folder)")
  endif()
  biomorph_mujoco_header_version("${dir}" header)
  biomorph_mujoco_version_number("${version}" expected)
  if(NOT header STREQUAL expected)
    message(FATAL_ERROR "MuJoCo in ${dir}: mjVERSION_HEADER is ${header}, but ${version} (${expected}) is pinned "
                        "in requirements.txt")
  endif()
  add_library(mujoco::mujoco SHARED IMPORTED GLOBAL)
  set_target_properties(mujoco::mujoco PROPERTIES
    IMPORTED_LOCATION "${library}"
    IMPORTED_SONAME "libmujoco.so.${version}"
    INTERFACE_INCLUDE_DIRECTORIES "${dir}/include")
endfunction()

function(biomorph_find_mujoco_wheel python version out_dir)
  if(NOT EXISTS "${python}")
    message(FATAL_ERROR "No Python at ${python}: run scripts/setup.sh (it makes .venv and installs "
                        "mujoco==${version}), or pass -DBIOMORPH_PYTHON=... or -DBIOMORPH_MUJOCO_DIR=...")
  endif()
  execute_process(
    COMMAND "${python}" -c
      "import importlib.metadata as md, importlib.util as u, os; s = u.find_spec('mujoco'); print(os.path.dirname(s.origin) if s else ''); print(md.version('mujoco') if s else '')"
    OUTPUT_VARIABLE answer RESULT_VARIABLE status ERROR_VARIABLE error OUTPUT_STRIP_TRAILING_WHITESPACE)
  string(REPLACE "\n" ";" answer "${answer}")
  list(LENGTH answer n)
  if(NOT status EQUAL 0 OR n LESS 2)
    message(FATAL_ERROR "${python} has no mujoco package (${error}): run scripts/setup.sh")
  endif()
  list(GET answer 0 dir)
  list(GET answer 1 found)
  if(NOT found STREQUAL version)
    message(FATAL_ERROR "${python} has mujoco ${found}, but ${version} is pinned in requirements.txt: "
                        "run scripts/setup.sh (pip install -r requirements.txt)")
  endif()
  set(${out_dir} "${dir}" PARENT_SCOPE)
endfunction()
