# biomorph::render - OSMesa offscreen rendering of MuJoCo scenes, overlays, video/PNG output.
# OpenGL comes from OSMesa only; nothing links EGL, GLX or libGL. MuJoCo resolves its GL functions
# through the first *GetProcAddress it finds (mujoco_gl_loader.h), so a linked EGL or GLX would be
# chosen over, or instead of, the OSMesa context the renderer draws into
# (tests/render/check_gl_linkage.cmake checks the linked libraries).
# The library is shared and links OSMesa and libpng privately; it links biomorph::plugin publicly
# (scene_geoms.h and bound_color.h, shared with the contact plugin's visualize callback), so
# loading it registers biomorph.contact and biomorph.tendon too.
find_package(PkgConfig REQUIRED)
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
find_package(PNG REQUIRED)

file(GLOB BIOMORPH_RENDER_SOURCES CONFIGURE_DEPENDS *.cc)
file(GLOB BIOMORPH_RENDER_HEADERS CONFIGURE_DEPENDS RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} *.h)

add_library(biomorph_render SHARED ${BIOMORPH_RENDER_SOURCES})
add_library(biomorph::render ALIAS biomorph_render)
set_target_properties(biomorph_render PROPERTIES EXPORT_NAME render OUTPUT_NAME biomorph_render
                      VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR})
biomorph_target_includes(biomorph_render)
target_link_libraries(biomorph_render PUBLIC biomorph_plugin mujoco::mujoco
                      PRIVATE PkgConfig::OSMESA PNG::PNG ${CMAKE_DL_LIBS})
biomorph_use_library_pch(biomorph_render)
biomorph_install_headers(${BIOMORPH_RENDER_HEADERS})
install(TARGETS biomorph_render EXPORT biomorphTargets
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
