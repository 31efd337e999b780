#include "cli/analyze_command.h"

#include <cmath>
#include <cstdio>
#include <vector>

#include <nlohmann/json.hpp>

#include "cli/cli_error.h"
#include "cli/model_session.h"
#include "controller/checks/force_margins.h"

namespace biomorph {

int RunAnalyze(const AnalyzeOptions& o) {
  ModelSession session(o.model, true);
  HandController* controller = session.controller.get();
  if (!controller) {
    throw CliError(kExitUsage, o.model + ": biomorph:controller: is missing; analyze needs the controller's configuration");
  }
  const mjModel* m = session.model.get();
  mjData* d = session.data;
  controller->UpdateNow(m, d);  // one explicit update at the initial state
  const ControlReport& r = controller->report();
  const ControlUpdate& update = controller->update();
  const ForceDistribution& dist = update.distribution();
  const ContactJacobian& jac = update.contact_jacobian();
  const Eigen::VectorXd& fbar = update.commanded();
  const Plant& plant = *session.plant;
  const int s = jac.rows();

  if (o.preload) {
    nlohmann::json pre;
    pre["about"] = "fbar* at the initial state of " + o.model +
                   " (biomorph analyze --preload): contact preload components in the key's order "
                   "(rolling f_x,f_y,f_z,m_z; hinge f_x,f_y,f_z,m_blocked,m_z), tendon preload t^ in N";
    pre["contacts"] = nlohmann::json::object();
    for (int j = 0; j < plant.num_contacts(); ++j) {
      const int o_j = jac.row_offset(j);
      std::vector<double> components(fbar.data() + o_j, fbar.data() + o_j + jac.row_count(j));
      pre["contacts"][plant.contact(d, j).name()] = components;
    }
    pre["tendons"] = nlohmann::json::object();
    for (int h = 0; h < plant.num_tendons(); ++h) pre["tendons"][plant.tendon(d, h).name()] = fbar(s + h);
    std::printf("%s\n", pre.dump(2).c_str());
    return kExitOk;
  }

  nlohmann::json out;
  out["model"] = o.model;
  out["nv"] = m->nv;
  out["s"] = s;
  out["r"] = plant.num_tendons();
  out["q"] = static_cast<int>(dist.q());
  out["rank_Gbar"] = static_cast<int>(dist.gbar_rank());
  out["dim_E"] = r.internal_dimension;
  out["dim_preload"] = static_cast<int>(dist.preload_dimension());
  out["optimizer"] = {{"status", ToString(r.optimizer_status)},
                      {"iterations", r.iterations},
                      {"smallest_margin", r.commanded_margin},
                      {"worst", r.worst.kind == BarrierConstraintKind::kNone ? "" : ToString(r.worst.kind)},
                      {"worst_index", r.worst.index}};
  out["contacts"] = nlohmann::json::array();
  for (int j = 0; j < plant.num_contacts(); ++j) {
    const ContactConfig& c = plant.contact(d, j).constants->config;
    const Vec3 p = fbar.segment<3>(jac.row_offset(j));
    const double spin = fbar(jac.row_offset(j) + jac.row_count(j) - 1);
    const ContactMargins mg = EvaluateContactMargins(p, {c.fmin, c.fmax, c.spring.friction});
    out["contacts"].push_back({{"name", c.name},
                               {"p_n", p.z()},
                               {"p_t", std::hypot(p.x(), p.y())},
                               {"spin", spin},
                               {"margin_normal", mg.normal},
                               {"margin_friction", mg.friction},
                               {"margin_module", std::isinf(mg.module) ? nlohmann::json(nullptr) : nlohmann::json(mg.module)}});
  }
  out["tendons"] = nlohmann::json::array();
  for (int h = 0; h < plant.num_tendons(); ++h) {
    const TendonConfig& t = plant.tendon(d, h).constants->config;
    const double tension = fbar(s + h);
    const TendonMargins mg = EvaluateTendonMargins(tension, {t.tmin, t.tmax});
    out["tendons"].push_back({{"name", t.name},
                              {"tension", tension},
                              {"margin_lower", mg.lower},
                              {"margin_upper", std::isinf(mg.upper) ? nlohmann::json(nullptr) : nlohmann::json(mg.upper)}});
  }
  if (o.json) {
    std::printf("%s\n", out.dump(2).c_str());
    return kExitOk;
  }
  std::printf("%s: force distribution at the initial configuration\n", o.model.c_str());
  std::printf("  nv = %d generalized coordinates, s = %d contact components, r = %d tendons, q = %d motors\n", static_cast<int>(m->nv), s,
              plant.num_tendons(), static_cast<int>(dist.q()));
  std::printf("  rank Gbar = %d, dim E (active internal forces) = %d, preload subspace = %d\n",
              static_cast<int>(dist.gbar_rank()), r.internal_dimension, static_cast<int>(dist.preload_dimension()));
  std::printf("  optimizer: %s after %d Newton steps, smallest margin %+.4g N%s%s\n\n", ToString(r.optimizer_status),
              r.iterations, r.commanded_margin, r.worst.kind == BarrierConstraintKind::kNone ? "" : " at ",
              r.worst.kind == BarrierConstraintKind::kNone ? "" : ToString(r.worst.kind));
  std::printf("  %-16s %9s %9s %9s %10s %10s %10s\n", "contact", "p_n (N)", "|p_t| (N)", "spin(Nm)", "p_n-fmin",
              "mu p_n-|pt|", "fmax-|p|");
  for (const auto& c : out["contacts"]) {
    std::printf("  %-16s %9.4f %9.4f %9.2e %10.4f %10.4f %10s\n", c["name"].get<std::string>().c_str(),
                c["p_n"].get<double>(), c["p_t"].get<double>(), c["spin"].get<double>(),
                c["margin_normal"].get<double>(), c["margin_friction"].get<double>(),
                c["margin_module"].is_null() ? "inf" : std::to_string(c["margin_module"].get<double>()).c_str());
  }
  std::printf("\n  %-16s %9s %10s %10s\n", "tendon", "t (N)", "t-tmin", "tmax-t");
  for (const auto& t : out["tendons"]) {
    std::printf("  %-16s %9.4f %10.4f %10s\n", t["name"].get<std::string>().c_str(), t["tension"].get<double>(),
                t["margin_lower"].get<double>(),
                t["margin_upper"].is_null() ? "inf" : std::to_string(t["margin_upper"].get<double>()).c_str());
  }
  return kExitOk;
}

}  // namespace biomorph
