# The virtual-spring contact and elastic-tendon laws, and the MuJoCo 2.2.2 adapter (issue 3).
# Test-only models live in tests/plugin/models (BIOMORPH_PLUGIN_TEST_MODEL_DIR); the scenes are
# the repository's models/ (BIOMORPH_MODEL_DIR).
function(biomorph_plugin_test name)
  biomorph_add_test(${name} ${ARGN})
  target_compile_definitions(${name} PRIVATE
    BIOMORPH_PLUGIN_TEST_MODEL_DIR="${CMAKE_CURRENT_SOURCE_DIR}/models")
endfunction()

biomorph_plugin_test(plugin_physics_test SOURCES virtual_spring_test.cc elastic_tendon_test.cc
                     LINK biomorph_core LABELS unit)
biomorph_plugin_test(plugin_config_test SOURCES config_test.cc LINK biomorph_plugin LABELS unit)
biomorph_plugin_test(plugin_callbacks_test SOURCES callbacks_test.cc contact_filter_test.cc
                     LINK biomorph_plugin LABELS unit)
biomorph_plugin_test(plugin_state_test SOURCES state_test.cc applied_force_test.cc
                     contact_options_test.cc
                     LINK biomorph_plugin LABELS unit)
biomorph_plugin_test(plugin_allocation_test SOURCES allocation_test.cc
                     LINK biomorph_plugin LABELS unit)
biomorph_plugin_test(plugin_scenario_test SOURCES sphere_rolling_test.cc static_equilibrium_test.cc
                     rolling_hinge_test.cc tendon_test.cc energy_test.cc
                     LINK biomorph_plugin LABELS scenario)
