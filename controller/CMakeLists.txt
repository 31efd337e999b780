# biomorph::controller_core - the MuJoCo-free controller mathematics: barrier optimizer (optimizer/),
#                             force distribution (distribution/), dynamics (dynamics/), reference
#                             trajectory (trajectory/), block-diagonal LU (linalg/). Each part adds its folder to the globs below.
file(GLOB BIOMORPH_CONTROLLER_CORE_SOURCES CONFIGURE_DEPENDS
  optimizer/*.cc distribution/*.cc dynamics/*.cc trajectory/*.cc checks/*.cc linalg/*.cc)
file(GLOB BIOMORPH_CONTROLLER_CORE_HEADERS CONFIGURE_DEPENDS RELATIVE ${CMAKE_CURRENT_SOURCE_DIR}
  optimizer/*.h distribution/*.h dynamics/*.h trajectory/*.h checks/*.h linalg/*.h)

add_library(biomorph_controller_core ${BIOMORPH_CONTROLLER_CORE_SOURCES})
add_library(biomorph::controller_core ALIAS biomorph_controller_core)
set_target_properties(biomorph_controller_core PROPERTIES
  EXPORT_NAME controller_core OUTPUT_NAME biomorph_controller_core)
biomorph_target_includes(biomorph_controller_core)
target_link_libraries(biomorph_controller_core PUBLIC biomorph_core Eigen3::Eigen)
biomorph_use_library_pch(biomorph_controller_core)
biomorph_install_headers(${BIOMORPH_CONTROLLER_CORE_HEADERS})
install(TARGETS biomorph_controller_core EXPORT biomorphTargets
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})


# biomorph::controller - the MuJoCo adapter: the inputs an update reads (control_inputs), contact
# Jacobians, the update (control_update), the pipelined loop (command_pipeline + background worker), the
# instantaneous loop's two-thread update (overlapped_update),
# which bodies are the hand holding the object (hand_selection), the explicitly stepped
# HandController and the plant monitor.
file(GLOB BIOMORPH_CONTROLLER_SOURCES CONFIGURE_DEPENDS mujoco/*.cc)
file(GLOB BIOMORPH_CONTROLLER_HEADERS CONFIGURE_DEPENDS RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} mujoco/*.h)
add_library(biomorph_controller SHARED ${BIOMORPH_CONTROLLER_SOURCES})
add_library(biomorph::controller ALIAS biomorph_controller)
set_target_properties(biomorph_controller PROPERTIES EXPORT_NAME controller OUTPUT_NAME biomorph_controller
                      VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR})
biomorph_target_includes(biomorph_controller)
find_package(Threads REQUIRED)
target_link_libraries(biomorph_controller PUBLIC biomorph_controller_core biomorph_plugin mujoco::mujoco
                      PRIVATE Threads::Threads)
biomorph_use_library_pch(biomorph_controller)
biomorph_install_headers(${BIOMORPH_CONTROLLER_HEADERS})
install(TARGETS biomorph_controller EXPORT biomorphTargets
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
