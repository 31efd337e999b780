#include "cli/run_summary.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "plugin/mujoco/config.h"

namespace biomorph {

void WarningLog::Add(const ControlReport& r) {
  if (r.message.empty()) return;
  const auto key = std::make_tuple(static_cast<int>(r.issue), static_cast<int>(r.worst.kind),
                                   r.issue == ControlIssue::kInfeasible ? r.worst.index : -1);
  auto it = entries_.find(key);
  if (it == entries_.end()) it = entries_.emplace(key, Entry{r.message, r.time, r.time, 0, 0.0}).first;
  Entry& e = it->second;
  ++e.count;
  e.last_time = r.time;
  if (r.issue == ControlIssue::kInfeasible) e.worst_amount = std::max(e.worst_amount, -r.commanded_margin);
}

std::vector<const WarningLog::Entry*> WarningLog::Entries() const {
  std::vector<const Entry*> out;
  for (const auto& [key, entry] : entries_) out.push_back(&entry);
  std::stable_sort(out.begin(), out.end(), [](const Entry* a, const Entry* b) { return a->first_time < b->first_time; });
  return out;
}

std::string Describe(const CheckKind kind, const Violation& v) {
  std::string text = std::string(ToString(kind)) + ": ";
  if (!v.element.empty()) text += v.element + " ";
  text += v.bound;
  if (!v.unit.empty()) {
    const bool degrees = v.unit == "rad";
    text += " by " + FormatNumber(degrees ? v.amount * 180.0 / M_PI : v.amount) + " " + (degrees ? "deg" : v.unit);
  }
  char at[64];
  std::snprintf(at, sizeof(at), " at t = %.4f s", v.time);
  return text + at;
}

nlohmann::json ToJson(const Violation& v) {
  return {{"time", v.time}, {"element", v.element}, {"bound", v.bound}, {"amount", v.amount}, {"unit", v.unit}};
}

nlohmann::json VerdictJson(const RunChecks& checks) {
  nlohmann::json out;
  const std::vector<const CheckOutcome*> failures = checks.failures();
  bool diverged = false;
  out["failures"] = nlohmann::json::array();
  for (const CheckOutcome* f : failures) {
    diverged |= f->kind == CheckKind::kDiverged;
    out["failures"].push_back({{"check", ToString(f->kind)},
                               {"count", f->count},
                               {"first", ToJson(f->first)},
                               {"worst", ToJson(f->worst)}});
  }
  out["verdict"] = failures.empty() ? "pass" : diverged ? "diverged" : "fail";
  const TrackingSummary& t = checks.tracking();
  if (checks.controlled()) {
    out["tracking"] = {{"updates", t.samples},
                       {"peak_position_error", t.peak_position},
                       {"peak_position_time", t.peak_position_time},
                       {"rms_position_error", t.rms_position},
                       {"final_position_error", t.final_position},
                       {"peak_orientation_error", t.peak_orientation},
                       {"peak_orientation_time", t.peak_orientation_time},
                       {"rms_orientation_error", t.rms_orientation},
                       {"final_orientation_error", t.final_orientation},
                       {"units", "m, rad, s"}};
    const VerdictSettings& s = checks.settings();
    out["tolerances"] = {{"max_position_error", s.max_position_error},
                         {"max_orientation_error", s.max_orientation_error},
                         {"allow_separation", s.allow_separation},
                         {"allow_slip", s.allow_slip}};
  }
  return out;
}

nlohmann::json WarningsJson(const WarningLog& warnings) {
  nlohmann::json out = nlohmann::json::array();
  for (const WarningLog::Entry* e : warnings.Entries()) {
    out.push_back({{"message", e->message},
                   {"first_time", e->first_time},
                   {"last_time", e->last_time},
                   {"updates", e->count},
                   {"worst_amount", e->worst_amount}});
  }
  return out;
}

}  // namespace biomorph
