biomorph_add_test(control_unit_test
  SOURCES controller_settings_test.cc force_margins_test.cc hand_initial_state_test.cc
  LINK biomorph_controller
  LABELS unit)
biomorph_add_test(control_hand_manipulation_test
  SOURCES hand_manipulation_test.cc
  LINK biomorph_controller
  LABELS scenario)
set_tests_properties(${control_hand_manipulation_test_TESTS} PROPERTIES TIMEOUT 600)
