biomorph_add_test(trajectory_test
  SOURCES object_trajectory_test.cc
  LINK biomorph_controller_core
  LABELS unit)
