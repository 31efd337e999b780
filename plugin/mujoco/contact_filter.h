// MuJoCo 2.2.2's built-in contact filter, reproduced: installing mjcb_contactfilter replaces it
// (mj_collideGeoms calls the callback *instead of* the built-in test), so the plugin's filter
// must apply the same test to every pair it does not own. The built-in test rejects a pair when
//  - neither contype1 & conaffinity2 nor contype2 & conaffinity1 is non-zero, or
//  - both geoms belong to the same weld body, or
//  - parent filtering is enabled (mjDSBL_FILTERPARENT not set), neither weld body is the world,
//    and one weld body is the weld parent of the other.
// tests/plugin/contact_filter_test.cc compares it with the built-in filter on whole scenes.
#pragma once

#include <mujoco/mujoco.h>

namespace biomorph {

// 1: reject the pair (no MuJoCo contact), 0: collide. Same convention as mjfConFilt.
int DefaultContactFilter(const mjModel* m, int geom1, int geom2);

}  // namespace biomorph
