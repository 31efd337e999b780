# The virtual-spring contact and elastic-tendon laws, and the MuJoCo engine plugins biomorph.contact
# and biomorph.tendon. Test-only models live in tests/plugin/models (BIOMORPH_PLUGIN_TEST_MODEL_DIR);
# the scenes are the repository's models/ (BIOMORPH_MODEL_DIR).
find_package(Threads REQUIRED)

function(biomorph_plugin_test name)
  biomorph_add_test(${name} ${ARGN})
  target_compile_definitions(${name} PRIVATE
    BIOMORPH_PLUGIN_TEST_MODEL_DIR="${CMAKE_CURRENT_SOURCE_DIR}/models")
endfunction()

biomorph_plugin_test(plugin_physics_test SOURCES virtual_spring_test.cc elastic_tendon_test.cc implicit_step_test.cc
                     deflection_rate_test.cc
                     LINK biomorph_core LABELS unit)
biomorph_plugin_test(plugin_implicit_stability_test SOURCES implicit_stability_test.cc free_contact_form_test.cc
                     backward_euler_rate_test.cc
                     LINK biomorph_plugin LABELS unit)
biomorph_plugin_test(plugin_geometric_stiffness_edge_test SOURCES geometric_stiffness_edge_test.cc LINK biomorph_plugin LABELS unit)
biomorph_plugin_test(plugin_turntable_test SOURCES turntable_test.cc LINK biomorph_plugin LABELS scenario)
biomorph_plugin_test(plugin_rolling_valley_edge_test SOURCES rolling_valley_edge_test.cc LINK biomorph_plugin LABELS unit)
biomorph_plugin_test(plugin_config_test SOURCES config_test.cc config_override_test.cc LINK biomorph_plugin LABELS unit asan)
biomorph_plugin_test(plugin_registration_test SOURCES registration_test.cc collision_check_test.cc
                     LINK biomorph_plugin LABELS unit asan)
biomorph_plugin_test(plugin_state_test SOURCES state_test.cc applied_force_test.cc contact_options_test.cc rigid_motion_test.cc
                     frame_motion_test.cc
                     visualize_test.cc
                     LINK biomorph_plugin LABELS unit asan)
biomorph_plugin_test(plugin_threads_test SOURCES threads_test.cc implicit_prepare_test.cc evaluation_runner_test.cc
                     LINK biomorph_plugin Threads::Threads LABELS unit asan)
biomorph_plugin_test(plugin_allocation_test SOURCES allocation_test.cc
                     LINK biomorph_plugin LABELS unit)
biomorph_plugin_test(plugin_point_contact_test SOURCES point_contact_test.cc LINK biomorph_plugin LABELS unit)
biomorph_plugin_test(plugin_scenario_test SOURCES sphere_rolling_test.cc static_equilibrium_test.cc
                     rolling_hinge_test.cc tendon_test.cc energy_test.cc
                     LINK biomorph_plugin LABELS scenario)
biomorph_plugin_test(plugin_passive_rolling_creep_test SOURCES passive_rolling_creep_test.cc LINK biomorph_plugin
                     LABELS scenario)

# Plain MuJoCo loads the plugin: a program that links only MuJoCo (not biomorph) loads the built
# library with mj_loadPluginLibrary and simulates models/hand3.xml.
biomorph_plugin_test(plugin_plain_mujoco_test SOURCES plain_mujoco_test.cc LINK mujoco::mujoco LABELS scenario)
target_compile_definitions(plugin_plain_mujoco_test PRIVATE
  BIOMORPH_PLUGIN_LIBRARY="$<TARGET_FILE:biomorph_plugin>")
add_dependencies(plugin_plain_mujoco_test biomorph_plugin)

# The version check: the plugin's own sources built as a library that expects MuJoCo 0.0.1
# (BIOMORPH_EXPECTED_MUJOCO_VERSION, register.cc), loaded by a MuJoCo-only program, must refuse
# to register. Built for this test only, never installed.
add_library(biomorph_plugin_expecting_other_mujoco MODULE ${BIOMORPH_PLUGIN_REGISTRATION}
            $<TARGET_OBJECTS:biomorph_plugin_objects>)
biomorph_target_includes(biomorph_plugin_expecting_other_mujoco)
target_link_libraries(biomorph_plugin_expecting_other_mujoco PRIVATE biomorph_core mujoco::mujoco)
target_compile_definitions(biomorph_plugin_expecting_other_mujoco PRIVATE BIOMORPH_EXPECTED_MUJOCO_VERSION=1)
biomorph_use_library_pch(biomorph_plugin_expecting_other_mujoco)
biomorph_plugin_test(plugin_version_refusal_test SOURCES version_refusal_test.cc LINK mujoco::mujoco LABELS unit)
target_compile_definitions(plugin_version_refusal_test PRIVATE
  BIOMORPH_OTHER_VERSION_LIBRARY="$<TARGET_FILE:biomorph_plugin_expecting_other_mujoco>"
  BIOMORPH_PLUGIN_LIBRARY="$<TARGET_FILE:biomorph_plugin>")
add_dependencies(plugin_version_refusal_test biomorph_plugin_expecting_other_mujoco biomorph_plugin)

# Second-order rolling under every integrator: MuJoCo in the loop, the body driven along the exact
# rolling loop of tests/kinematics' harness.
biomorph_plugin_test(plugin_rolling_order_test SOURCES rolling_order_test.cc
                     LINK biomorph_plugin biomorph_kinematics_test_harness LABELS scenario)
# The atlas: a ball rolled over a pole and along long random paths switches charts without a
# clamped step.
biomorph_plugin_test(plugin_atlas_test SOURCES atlas_test.cc LINK biomorph_plugin LABELS scenario)
