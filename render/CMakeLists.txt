# biomorph::render - OSMesa offscreen rendering of MuJoCo 2.2.2 scenes, overlays, video/PNG output.
# Only OSMesa is linked for OpenGL: libmujoco's GL loader looks for GLX, then GL, then EGL, then OSMesa
# in the process, so linking GLX or EGL would make it resolve GL functions against the wrong library.
# The library is shared and links OSMesa and libpng privately, so the installed export names only
# mujoco::mujoco (found by biomorphConfig.cmake).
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
target_link_libraries(biomorph_render PUBLIC mujoco::mujoco PRIVATE PkgConfig::OSMESA PNG::PNG)
biomorph_install_headers(${BIOMORPH_RENDER_HEADERS})
install(TARGETS biomorph_render EXPORT biomorphTargets
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
