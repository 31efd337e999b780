biomorph_add_test(dynamics_test
  SOURCES chain_dynamics_test.cc computed_torque_test.cc
  LINK biomorph_controller_core
  LABELS unit)
biomorph_add_test(dynamics_mujoco_test
  SOURCES mujoco_free_body_test.cc
  LINK biomorph_controller_core mujoco::mujoco
  LABELS unit)
