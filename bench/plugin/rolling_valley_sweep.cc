// rolling_valley_sweep: the preloaded contact's rolling mode (tests/plugin/rolling_valley_scene.h)
// across timesteps, for one contact stiffness and integration form: for each timestep, given as a
// fraction of the mode's explicit edge h* = 23.9 ms, the largest |x| over the run relative to the
// explicit scheme's invariant bound (1: as the explicit scheme; >> 1: growing), and the oscillation's
// rotation per step over the last 1000 steps (from its sign changes) beside the explicit scheme's.
// It measures what plugin/README.md "Integration" states about that mode; no figure is asserted.
//
//   rolling_valley_sweep [--integration implicit|backward_euler|explicit] [--stiffness K_t,K_r]
//                        [--damping D_t,D_r] [--steps N] [--factors f1,f2,...]
#include <unistd.h>

#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "tests/plugin/rolling_valley_scene.h"

namespace {

using namespace biomorph::test::valley;

// The scene's file, owned by this run (its name carries the process id) and removed at exit.
class SceneFile {
 public:
  explicit SceneFile(const std::string& xml)
      : path_((std::filesystem::temp_directory_path() / ("rolling_valley_sweep_" + std::to_string(::getpid()) + ".xml"))
                  .string()) {
    std::ofstream out(path_);
    out << xml;
    if (!out) throw std::runtime_error("rolling_valley_sweep: cannot write " + path_);
  }
  ~SceneFile() {
    std::error_code ignored;
    std::filesystem::remove(path_, ignored);
  }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"The preloaded contact's rolling mode across timesteps (plugin/README.md, Integration)"};
  Contact contact;
  int steps = 8000;
  std::vector<double> factors = {0.1, 0.2, 0.3, 0.45, 0.5, 0.6, 0.75, 0.9};
  app.add_option("--integration", contact.integration, "the contact's integration form")
      ->check(CLI::IsMember({"implicit", "backward_euler", "explicit"}));
  // Numbers and commas only: the text goes into the scene's MJCF, where the plugin checks its values.
  const CLI::Validator numbers(
      [](const std::string& text) {
        return text.find_first_not_of("0123456789.eE+-,") == std::string::npos ? std::string()
                                                                             : "numbers separated by commas";
      },
      "K_t,K_r");
  app.add_option("--stiffness", contact.stiffness, "the contact's stiffness (translational, rotational)")
      ->check(numbers)
      ->capture_default_str();
  app.add_option("--damping", contact.damping, "the contact's damping (translational, rotational)")
      ->check(numbers)
      ->capture_default_str();
  app.add_option("--steps", steps, "steps per timestep")->check(CLI::Range(1000, 1000000))->capture_default_str();
  app.add_option("--factors", factors, "timesteps as fractions of the explicit edge, in (0, 2)")
      ->delimiter(',')
      ->check(CLI::Range(1e-3, 1.999));
  CLI11_PARSE(app, argc, argv);
  try {
    std::printf("stiffness %s, damping %s, integration %s, %d steps; omega = %.2f rad/s, h* = %.2f ms\n",
                contact.stiffness.c_str(), contact.damping.c_str(),
                contact.integration.empty() ? "implicit (default)" : contact.integration.c_str(), steps, Omega(),
                1e3 * Edge());
    std::printf("| h / h* | h (ms) | peak / explicit bound | rotation per step (deg) | explicit scheme's (deg) |\n");
    std::printf("| --- | --- | --- | --- | --- |\n");
    for (const double factor : factors) {
      const double h = factor * Edge();
      const SceneFile scene(SceneXml(h, contact));
      const Run run = Roll(scene.path(), steps);
      std::string rotation = "-";
      if (run.finite) {
        int changes = 0;
        for (size_t i = run.x.size() - 999; i < run.x.size(); ++i) changes += (run.x[i] > 0) != (run.x[i - 1] > 0);
        rotation = std::to_string(180.0 * changes / 999.0).substr(0, 5);
      }
      std::printf("| %.3f | %.2f | %.3g%s | %s | %.1f |\n", factor, 1e3 * h, run.peak / ExplicitBound(h),
                  run.finite ? "" : " (left the 1 mm bottom)", rotation.c_str(), ExplicitAngle(h) * 180.0 / M_PI);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 1;
  }
  return 0;
}
