// Whether MuJoCo's own collision detection would make contacts between two geoms. The plugin owns
// the pairs of its contacts, so MuJoCo must leave them alone: there is no plugin hook for collision
// filtering, so the model must exclude them, and the plugin checks that it does (contact_model.cc).
// MuJoCo collides a pair when it is an explicit <contact><pair>, or when its broadphase keeps it:
// contype/conaffinity compatible (contype1 & conaffinity2 or contype2 & conaffinity1), different weld
// bodies, not both without dofs, not a weld parent and child (unless the filterparent flag is
// disabled), and the bodies not in a <contact><exclude>. tests/plugin/collision_check_test.cc
// compares it with MuJoCo's mj_collision on whole scenes.
#pragma once

#include <string>

#include <mujoco/mujoco.h>

namespace biomorph {

// Empty when MuJoCo never collides geoms g1 and g2 of m; else why it does (for a message).
std::string MujocoCollision(const mjModel* m, int g1, int g2);

}  // namespace biomorph
