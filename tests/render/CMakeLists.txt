if(NOT TARGET biomorph_render)  # BIOMORPH_BUILD_RENDER=OFF
  return()
endif()
# Tests of render/ (label "render"): pure logic (frame clock, colour maps), OSMesa images of a known
# scene (tests/render/scene.xml), and video/PNG output checked with ffprobe and libpng.
find_package(PNG REQUIRED)

biomorph_add_test(render_logic_test SOURCES frame_clock_test.cc bound_color_test.cc mujoco_error_guard_test.cc
                  LINK biomorph::render LABELS "render;unit")
biomorph_add_test(render_image_test SOURCES render_image_test.cc lsan_suppressions.cc
                  LINK biomorph::render LABELS "render;unit")
biomorph_add_test(render_output_test SOURCES render_output_test.cc lsan_suppressions.cc
                  LINK biomorph::render PNG::PNG LABELS "render;unit")
foreach(t render_image_test render_output_test)
  target_compile_definitions(${t} PRIVATE BIOMORPH_RENDER_TEST_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
endforeach()
