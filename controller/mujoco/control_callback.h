// The control callback: MuJoCo 2.2.2 has one global mjcb_control, so the controller registers
// (model, data) -> HandController pairs here and the callback runs the one for the mjData it is
// called with. It chains whatever callback was installed before, and ignores data it does not know
// (the compile-time test step, scratch data, other models).
#pragma once

#include <mujoco/mujoco.h>

namespace biomorph {

class HandController;

// Runs controller->Update(m, d) from mjcb_control whenever d is stepped or forwarded. The
// controller must outlive the registration (DetachController before destroying it).
void AttachController(const mjModel* m, mjData* d, HandController* controller);
void DetachController(const mjData* d);

}  // namespace biomorph
