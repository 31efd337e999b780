biomorph_add_test(control_unit_test
  SOURCES background_worker_test.cc command_delay_test.cc controller_settings_test.cc force_margins_test.cc hand_initial_state_test.cc
          hand_selection_test.cc
          control_update_test.cc plant_monitor_test.cc controller_attachment_test.cc
  LINK biomorph_controller
  LABELS unit asan)
biomorph_add_test(control_hand_manipulation_test
  SOURCES hand_manipulation_test.cc
  LINK biomorph_controller
  LABELS scenario)
set_tests_properties(${control_hand_manipulation_test_TESTS} PROPERTIES TIMEOUT 600)
biomorph_add_test(control_waypoint_manipulation_test
  SOURCES waypoint_manipulation_test.cc
  LINK biomorph_controller
  LABELS scenario)

# The planar-finger variant of the hand is generated at test time by scripts/make_hand.py (the
# generator needs the project's environment and the built Python package).
if(TARGET biomorph_python)
  target_compile_definitions(control_unit_test PRIVATE BIOMORPH_PYTHON3="${BIOMORPH_PYTHON}"
                             BIOMORPH_MAKE_HAND="${BIOMORPH_SOURCE_ROOT}/scripts/make_hand.py")
  add_dependencies(control_unit_test biomorph_python)
endif()
biomorph_add_test(control_no_allocation_test
  SOURCES controller_no_allocation_test.cc
  LINK biomorph_controller
  LABELS unit)
