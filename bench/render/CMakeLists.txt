if(NOT TARGET biomorph_render)  # BIOMORPH_BUILD_RENDER=OFF
  return()
endif()
# render_bench: frames per second of render (+ H.264 encode) at 640x480 for a model, and in the
# same run the time of Debian's mujoco-record on the same model at the same size.
# mujoco-record opens an invisible GLFW window, which needs an X display; on a headless machine
# the benchmark reruns it with a tiny LD_PRELOAD shim that answers its four GLFW calls with an
# OSMesa context (what record.cc's own MJ_OSMESA build does), so the comparison still runs.
find_package(PkgConfig REQUIRED)
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)

add_library(biomorph_glfw_osmesa_shim MODULE glfw_osmesa_shim.cc)
target_link_libraries(biomorph_glfw_osmesa_shim PRIVATE PkgConfig::OSMESA)

add_executable(render_bench render_bench.cc)
target_link_libraries(render_bench PRIVATE biomorph::render benchmark::benchmark)
add_dependencies(render_bench biomorph_glfw_osmesa_shim)
target_compile_definitions(render_bench PRIVATE
  BIOMORPH_MODEL_DIR="${BIOMORPH_MODEL_DIR}"
  BIOMORPH_RENDER_TEST_SCENE="${BIOMORPH_SOURCE_ROOT}/tests/render/scene.xml"
  BIOMORPH_GLFW_SHIM="$<TARGET_FILE:biomorph_glfw_osmesa_shim>")
