# render_bench: frames per second of render (+ H.264 encode) for a model at 640x480 by default,
# and in the same run MuJoCo's own Python renderer (mujoco.Renderer with MUJOCO_GL=osmesa, from the
# wheel of BIOMORPH_PYTHON) on the same model, size and frame schedule (mujoco_renderer_fps.py).
add_executable(render_bench render_bench.cc)
target_link_libraries(render_bench PRIVATE biomorph::render benchmark::benchmark)
target_compile_definitions(render_bench PRIVATE
  BIOMORPH_MODEL_DIR="${BIOMORPH_MODEL_DIR}"
  BIOMORPH_RENDER_TEST_SCENE="${BIOMORPH_SOURCE_ROOT}/tests/render/scene.xml"
  BIOMORPH_PYTHON_EXE="${BIOMORPH_PYTHON}"
  BIOMORPH_RENDER_BENCH_SCRIPT="${CMAKE_CURRENT_SOURCE_DIR}/mujoco_renderer_fps.py"
  BIOMORPH_PLUGIN_LIBRARY="$<TARGET_FILE:biomorph_plugin>")
