if(NOT TARGET biomorph_render)  # BIOMORPH_BUILD_RENDER=OFF
  return()
endif()
# Tests of render/ (label "render"): pure logic (frame clock, colour maps, the error guard), OSMesa
# images of a known scene (tests/render/scene.xml) and of the contact plugin's force arrow
# (models/sphere_plane.xml), MuJoCo's GL loader on OSMesa, the linked libraries, and video/PNG
# output checked with ffprobe and libpng.
find_package(PNG REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)

biomorph_add_test(render_logic_test SOURCES frame_clock_test.cc bound_color_test.cc mujoco_error_guard_test.cc
                  LINK biomorph::render LABELS "render;unit")
# biomorph::plugin is linked so that biomorph.contact is registered for models/sphere_plane.xml.
biomorph_add_test(render_image_test SOURCES render_image_test.cc contact_arrow_image_test.cc lsan_suppressions.cc
                  LINK biomorph::render biomorph::plugin LABELS "render;unit")
biomorph_add_test(render_gl_loader_test SOURCES gl_loader_test.cc lsan_suppressions.cc
                  LINK biomorph::render PkgConfig::OSMESA ${CMAKE_DL_LIBS} LABELS "render;unit")
biomorph_add_test(render_output_test SOURCES render_output_test.cc lsan_suppressions.cc
                  LINK biomorph::render PNG::PNG LABELS "render;unit")
foreach(t render_image_test render_gl_loader_test render_output_test)
  target_compile_definitions(${t} PRIVATE BIOMORPH_RENDER_TEST_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
endforeach()

# Headless: the image tests again with no X or Wayland display and no MUJOCO_GL in the environment.
add_test(NAME render_image_test_without_display
         COMMAND ${CMAKE_COMMAND} -E env --unset=DISPLAY --unset=WAYLAND_DISPLAY --unset=MUJOCO_GL
                 $<TARGET_FILE:render_image_test>)
# Linkage: the renderer library and a render test program link OpenGL through OSMesa only.
add_test(NAME render_gl_linkage
         COMMAND ${CMAKE_COMMAND} "-DFILES=$<TARGET_FILE:biomorph_render>;$<TARGET_FILE:render_image_test>"
                 "-DOSMESA_USERS=$<TARGET_FILE:biomorph_render>"
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/check_gl_linkage.cmake)
set_tests_properties(render_image_test_without_display render_gl_linkage PROPERTIES LABELS "render;unit")
