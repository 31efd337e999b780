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
  ModelSession session(o.model, true, o.set);
  HandController* controller = session.controller.get();
  if (!controller) {
    throw CliError(kExitUsage, o.model + ": biomorph:controller: is missing; analyze needs the controller's configuration");
  }
  const mjModel* m = session.model.get();
  mjData* d = session.data;
  const std::string preload_warning = session.PreloadMismatch();
  if (!preload_warning.empty()) std::fprintf(stderr, "warning: %s: %s\n", o.model.c_str(), preload_warning.c_str());
  controller->UpdateNow(m, d);  // one explicit update at the initial state
  const ControlReport& r = controller->report();
  const ControlUpdate& update = controller->update();
  const ForceDistribution& dist = update.distribution();
  const ContactJacobian& jac = update.contact_jacobian();
  const Eigen::VectorXd& fbar = update.commanded();
  const Plant& plant = update.plant();  // the controller's contacts and tendons, in fbar's order
  const int s = jac.rows();

  if (!r.ok) {
    // A failed update computed no forces: there is nothing to tabulate, only why.
    const char* verdict = r.issue == ControlIssue::kSingularHand ? "singular" : "failed";
    if (o.json) {
      std::printf("%s\n", nlohmann::json{{"model", o.model}, {"feasible", false}, {"verdict", verdict},
                                         {"issue", ToString(r.issue)}, {"message", r.message}}
                               .dump(2)
                               .c_str());
    } else {
      std::printf("%s: %s: the controller's update at the initial configuration failed: %s\n", o.model.c_str(),
                  verdict, r.message.c_str());
    }
    return kExitFailedCheck;
  }
  if (o.preload) {
    nlohmann::json pre;
    pre["about"] = "fbar* at the initial state of " + o.model +
                   " (biomorph analyze --preload): contact preload components in the key's order "
                   "(rolling f_x,f_y,f_z,m_z; hinge f_x,f_y,f_z,m_blocked,m_z; point f_x,f_y,f_z), tendon preload t^ in N";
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
  // The smallest margin of the commanded forces, on the same measures as the table and the plant
  // monitor (friction: mu p_n - |p_t|); the optimizer's own constraint (p_n - alpha |p|, alpha =
  // 1/sqrt(1 + mu^2)) is reported beside it under its own name.
  WorstMargin smallest;
  out["contacts"] = nlohmann::json::array();
  for (int j = 0; j < plant.num_contacts(); ++j) {
    const ContactConfig& c = plant.contact(d, j).constants->config;
    const Vec3 p = fbar.segment<3>(jac.row_offset(j));
    const double spin = jac.spin_row(j) < 0 ? 0.0 : fbar(jac.spin_row(j));  // a point contact's spin is free
    const ContactMargins mg = EvaluateContactMargins(p, {c.fmin, c.fmax, c.spring.friction});
    smallest.Consider(mg.normal, "contact", c.name, "normal (p_n - f_min)", 0.0);
    smallest.Consider(mg.friction, "contact", c.name, "friction (mu p_n - |p_t|)", 0.0);
    smallest.Consider(mg.module, "contact", c.name, "module (f_max - |p|)", 0.0);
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
    smallest.Consider(mg.lower, "tendon", t.name, "lower (t - t_min)", 0.0);
    smallest.Consider(mg.upper, "tendon", t.name, "upper (t_max - t)", 0.0);
    out["tendons"].push_back({{"name", t.name},
                              {"tension", tension},
                              {"margin_lower", mg.lower},
                              {"margin_upper", std::isinf(mg.upper) ? nlohmann::json(nullptr) : nlohmann::json(mg.upper)}});
  }
  const bool feasible = smallest.value >= 0.0;
  out["feasible"] = feasible;
  out["verdict"] = feasible ? "feasible" : "infeasible";
  out["smallest_margin"] = {{"value", smallest.value}, {"where", smallest.where}};
  if (!preload_warning.empty()) out["preload_warning"] = preload_warning;
  const int exit_code = feasible ? kExitOk : kExitFailedCheck;
  if (o.json) {
    std::printf("%s\n", out.dump(2).c_str());
    return exit_code;
  }
  std::printf("%s: force distribution at the initial configuration\n", o.model.c_str());
  std::printf("  nv = %d generalized coordinates, s = %d contact components, r = %d tendons, q = %d motors\n", static_cast<int>(m->nv), s,
              plant.num_tendons(), static_cast<int>(dist.q()));
  std::printf("  rank Gbar = %d, dim E (active internal forces) = %d, preload subspace = %d\n",
              static_cast<int>(dist.gbar_rank()), r.internal_dimension, static_cast<int>(dist.preload_dimension()));
  const std::string worst_element =
      r.worst.kind == BarrierConstraintKind::kNone ? ""
      : (r.worst.kind == BarrierConstraintKind::kTendonMax || r.worst.kind == BarrierConstraintKind::kTendonMin)
          ? plant.tendon(d, r.worst.index).name()
          : plant.contact(d, r.worst.index).name();
  std::printf("  %s: smallest margin %+.4g N at %s\n", feasible ? "FEASIBLE" : "INFEASIBLE", smallest.value,
              smallest.where.c_str());
  std::printf("  optimizer: %s after %d Newton steps; its smallest barrier-constraint margin %+.4g N at %s%s%s\n",
              ToString(r.optimizer_status), r.iterations, r.commanded_margin,
              r.worst.kind == BarrierConstraintKind::kNone ? "none" : ToString(r.worst.kind),
              worst_element.empty() ? "" : " of ", worst_element.c_str());
  std::printf("  (the optimizer's friction constraint is p_n - |p| / sqrt(1 + mu^2); the table's is mu p_n - |p_t|)\n\n");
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
  return exit_code;
}

}  // namespace biomorph
