biomorph_add_test(trajectory_test
  SOURCES object_trajectory_test.cc waypoint_trajectory_test.cc
  LINK biomorph_controller_core
  LABELS unit)
biomorph_add_test(trajectory_settings_test
  SOURCES waypoint_settings_test.cc
  LINK biomorph_controller
  LABELS unit asan)
