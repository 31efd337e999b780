# biomorph::core   - the MuJoCo-free mathematics: rigid motions, surfaces, contact kinematics,
#                    virtual springs, elastic tendons (geometry/, surfaces/, kinematics/, physics/).
# biomorph::plugin - the MuJoCo engine plugins biomorph.contact and biomorph.tendon (mujoco/): a shared
#                    library that registers them when loaded (mj_loadPluginLibrary or linking).
file(GLOB BIOMORPH_CORE_SOURCES CONFIGURE_DEPENDS
  geometry/*.cc surfaces/*.cc kinematics/*.cc physics/*.cc)
file(GLOB BIOMORPH_CORE_HEADERS CONFIGURE_DEPENDS RELATIVE ${CMAKE_CURRENT_SOURCE_DIR}
  geometry/*.h surfaces/*.h kinematics/*.h physics/*.h)

add_library(biomorph_core ${BIOMORPH_CORE_SOURCES})
add_library(biomorph::core ALIAS biomorph_core)
set_target_properties(biomorph_core PROPERTIES EXPORT_NAME core OUTPUT_NAME biomorph_core)
biomorph_target_includes(biomorph_core)
target_link_libraries(biomorph_core PUBLIC Eigen3::Eigen)
# Programs that link biomorph see Eigen's objects laid out as biomorph does (CMakeLists.txt).
target_compile_definitions(biomorph_core INTERFACE ${BIOMORPH_EIGEN_DEFINITIONS})
biomorph_use_library_pch(biomorph_core)
biomorph_install_headers(${BIOMORPH_CORE_HEADERS})

file(GLOB BIOMORPH_PLUGIN_SOURCES CONFIGURE_DEPENDS mujoco/*.cc)
file(GLOB BIOMORPH_PLUGIN_HEADERS CONFIGURE_DEPENDS RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} mujoco/*.h)
# The adapter's objects but the registration (mujoco/register.cc), compiled once: the library adds
# its registration, and a test-only build of the library adds one that expects another MuJoCo
# version (tests/plugin/CMakeLists.txt).
set(BIOMORPH_PLUGIN_REGISTRATION ${CMAKE_CURRENT_SOURCE_DIR}/mujoco/register.cc CACHE INTERNAL "")
list(REMOVE_ITEM BIOMORPH_PLUGIN_SOURCES ${BIOMORPH_PLUGIN_REGISTRATION})
add_library(biomorph_plugin_objects OBJECT ${BIOMORPH_PLUGIN_SOURCES})
biomorph_target_includes(biomorph_plugin_objects)
target_link_libraries(biomorph_plugin_objects PUBLIC biomorph_core mujoco::mujoco)
biomorph_use_library_pch(biomorph_plugin_objects)

add_library(biomorph_plugin SHARED ${BIOMORPH_PLUGIN_REGISTRATION} $<TARGET_OBJECTS:biomorph_plugin_objects>)
add_library(biomorph::plugin ALIAS biomorph_plugin)
set_target_properties(biomorph_plugin PROPERTIES EXPORT_NAME plugin OUTPUT_NAME biomorph_plugin
                      VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR})
biomorph_target_includes(biomorph_plugin)
target_link_libraries(biomorph_plugin PUBLIC biomorph_core mujoco::mujoco)
biomorph_use_library_pch(biomorph_plugin)
biomorph_install_headers(${BIOMORPH_PLUGIN_HEADERS})
install(TARGETS biomorph_plugin EXPORT biomorphTargets
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})

install(TARGETS biomorph_core EXPORT biomorphTargets
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
