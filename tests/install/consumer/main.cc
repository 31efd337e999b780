// Uses an installed biomorph from a project of one's own (the README's C++ recipe): the plugins
// registered by linking biomorph::plugin (through biomorph::controller), the model loaded by plain
// mj_loadXML, the plant's forces read through biomorph::Plant, the controller stepped explicitly.
//   hold_the_ball MODEL SECONDS   exits 0 when the controlled grasp held the object the whole time
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

#include <Eigen/Core>
#include <mujoco/mujoco.h>

#include "controller/mujoco/controller_settings.h"
#include "controller/mujoco/hand_controller.h"
#include "plugin/mujoco/plant.h"

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: hold_the_ball MODEL SECONDS\n");
    return 2;
  }
  const std::string path = argv[1];
  char error[1000] = "";
  mjModel* m = mj_loadXML(path.c_str(), nullptr, error, sizeof(error));
  if (!m) {
    std::fprintf(stderr, "%s: %s\n", path.c_str(), error);
    return 2;
  }
  mjData* d = mj_makeData(m);
  int status = 0;
  try {
    biomorph::HandController controller(m, biomorph::ReadControllerSettings(m, path), path);
    const biomorph::Plant& plant = controller.plant();
    mj_forward(m, d);
    double smallest_normal = INFINITY;
    while (d->time < std::atof(argv[2])) {
      if (!controller.Step(m, d)) {  // the first Step attaches the controller to d
        std::fprintf(stderr, "diverged at t = %g s\n", d->time);
        return 1;
      }
      for (int k = 0; k < plant.num_contacts(); ++k) {
        smallest_normal = std::fmin(smallest_normal, plant.contact(d, k).normal_force());
      }
    }
    const biomorph::ControlReport& r = controller.report();
    // EIGEN_MAX_ALIGN_BYTES: the alignment this program's Eigen uses (Eigen computes it when the
    // build does not give it), which must be the library's (tests/install/install_test.cmake).
    std::printf("t = %.3f s: %d updates, tracking %.4f mm, smallest normal force %.4f N, MuJoCo %s, Eigen alignment %d bytes\n",
                d->time, r.updates, r.position_error * 1e3, smallest_normal, mj_versionString(),
                static_cast<int>(EIGEN_MAX_ALIGN_BYTES));
    status = r.ok && smallest_normal > 0.0 && r.position_error < 1e-3 ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s\n", e.what());
    status = 2;
  }
  mj_deleteData(d);
  mj_deleteModel(m);
  return status;
}
