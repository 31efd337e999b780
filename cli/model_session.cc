#include "cli/model_session.h"

#include <sys/stat.h>

#include <cmath>
#include <vector>

#include "cli/cli_error.h"
#include "controller/mujoco/controller_settings.h"

namespace biomorph {
std::vector<ConfigOverride> ParseOverrides(const std::vector<std::string>& texts) {
  std::vector<ConfigOverride> out;
  for (const std::string& text : texts) {
    try {
      out.push_back(ParseSettingOverride(text));
    } catch (const ConfigError& e) {
      throw CliError(kExitUsage, e.what());
    }
  }
  return out;
}

ModelSession::ModelSession(const std::string& path, bool with_controller, const std::vector<std::string>& overrides) {
  const std::vector<ConfigOverride> parsed = ParseOverrides(overrides);
  struct stat info;
  if (stat(path.c_str(), &info) != 0) throw CliError(kExitUsage, "cannot open model " + path + ": no such file");
  if (!S_ISREG(info.st_mode)) {
    throw CliError(kExitUsage, "cannot open model " + path + ": " +
                                   (S_ISDIR(info.st_mode) ? "it is a directory" : "it is not a regular file"));
  }
  try {
    model = LoadModel(path, parsed);
    data_owner = MakeData(model.get());
    data = data_owner.get();
    plant = std::make_unique<Plant>(model.get());
    // Checked with or without the controller: a misspelt biomorph element is an error either way.
    const bool configured = HasControllerConfig(model.get(), path);
    if (with_controller && configured) {
      controller = std::make_unique<HandController>(model.get(), ReadControllerSettings(model.get(), path), path);
    }
  } catch (const CliError&) {
    throw;
  } catch (const std::exception& e) {
    throw CliError(kExitUsage, e.what());
  }
  mj_forward(model.get(), data);  // the plugin's evaluation at the initial pose
  if (controller) controller->Reset(data);
}

bool ModelSession::Step() {
  if (controller) return controller->Step(model.get(), data);
  const int resets = DivergenceResets(data);
  mj_step(model.get(), data);
  return DivergenceResets(data) == resets;
}

std::string ModelSession::PreloadMismatch() {
  if (!controller) return "";
  const mjModel* m = model.get();
  std::vector<mjtNum> ctrl(data->ctrl, data->ctrl + m->nu);
  controller->UpdateNow(m, data);
  const ControlUpdate& u = controller->update();
  const Plant& hand = u.plant();  // the controller's contacts and tendons, in fbar's order
  const Eigen::VectorXd& fbar = u.commanded();
  const ContactJacobian& jac = u.contact_jacobian();
  const bool ok = controller->report().ok;
  std::string worst;
  double worst_excess = 0.0, worst_difference = 0.0;
  int differing = 0;
  auto consider = [&](const std::string& name, double stored, double requested) {
    const double difference = std::abs(stored - requested);
    const double excess = difference - (0.01 + 0.01 * std::abs(requested));
    if (excess <= 0.0) return;
    ++differing;
    if (excess > worst_excess) worst_excess = excess, worst_difference = difference, worst = name;
  };
  if (ok) {
    for (int j = 0; j < hand.num_contacts(); ++j) {
      const ContactConfig& c = hand.contact(data, j).constants->config;
      for (int row = jac.row_offset(j); row < jac.row_offset(j) + jac.row_count(j); ++row) {
        consider(c.name, c.spring.preload(jac.component(row)), fbar(row));
      }
    }
    for (int h = 0; h < hand.num_tendons(); ++h) {
      const TendonConfig& t = hand.tendon(data, h).constants->config;
      consider(t.name, t.preload, fbar(jac.rows() + h));
    }
  }
  std::copy(ctrl.begin(), ctrl.end(), data->ctrl);
  mj_forward(m, data);
  controller->Reset(data);
  if (differing == 0) return "";
  return "the stored preload differs from the controller's first request at the initial state in " +
         std::to_string(differing) + " component(s), most at " + worst + " (by " + FormatNumber(worst_difference) +
         " N or N m): the hand starts out of equilibrium; regenerate the preload (models/README.md)";
}

}  // namespace biomorph
