#include "controller/mujoco/run_checks.h"

#include <algorithm>
#include <cmath>

namespace biomorph {
namespace {

// Violations of a plant bound smaller than this are round-off (a slipping contact's force is put on
// its cone, a tension on a bound to the last bit), not failures.
constexpr double kRoundOff = 1e-9;  // N

bool Listed(const std::vector<std::string>& names, const std::string& name) {
  return std::find(names.begin(), names.end(), name) != names.end() ||
         (names.size() == 1 && names[0] == "all");
}

// What a failed update's issue says about the hand, as a verdict names the bound.
const char* IssueBound(ControlIssue issue) {
  switch (issue) {
    case ControlIssue::kSingularHand: return "singular (A_h singular, or Gbar rank deficient)";
    case ControlIssue::kDistribution: return "force distribution failed";
    case ControlIssue::kNonFinite: return "non-finite force request";
    case ControlIssue::kInfeasible:
    case ControlIssue::kNone: break;
  }
  return "update failed";
}

}  // namespace

const char* ToString(CheckKind kind) {
  switch (kind) {
    case CheckKind::kContactBound: return "contact_bound";
    case CheckKind::kTendonBound: return "tendon_bound";
    case CheckKind::kSeparation: return "separation";
    case CheckKind::kSlip: return "slip";
    case CheckKind::kTracking: return "tracking";
    case CheckKind::kSingularHand: return "singular_hand";
    case CheckKind::kController: return "controller";
    case CheckKind::kDiverged: return "diverged";
  }
  return "?";
}

RunChecks::RunChecks(const mjModel* m, const mjData* d, bool controlled, const VerdictSettings& settings)
    : plant_(m), controlled_(controlled), settings_(settings) {
  for (int j = 0; j < plant_.num_contacts(); ++j) {
    const std::string& name = plant_.contact(d, j).constants->config.name;
    may_separate_.push_back(Listed(settings_.allow_separation, name));
    may_slip_.push_back(Listed(settings_.allow_slip, name));
  }
  for (int k = 0; k < kNumCheckKinds; ++k) outcomes_[k].kind = static_cast<CheckKind>(k);
}

void RunChecks::Record(CheckKind kind, double time, const std::string& element, const char* bound, double amount,
                       const char* unit) {
  CheckOutcome& o = outcomes_[static_cast<int>(kind)];
  ++o.count;
  if (o.count == 1) o.first = {time, element, bound, amount, unit};
  if (o.count == 1 || amount > o.worst.amount) o.worst = {time, element, bound, amount, unit};
}

void RunChecks::ObserveStep(const mjData* d, const PlantMonitor& monitor) {
  if (!controlled_) return;
  for (int j = 0; j < plant_.num_contacts(); ++j) {
    const ContactView c = plant_.contact(d, j);
    const ContactMargins& mg = monitor.contacts()[j];
    const std::string& name = c.constants->config.name;
    // One violation per contact and step: its most violated bound.
    const char* bound = nullptr;
    double amount = kRoundOff;
    if (-mg.normal > amount) amount = -mg.normal, bound = "normal (p_n - f_min)";
    if (-mg.friction > amount) amount = -mg.friction, bound = "friction (mu p_n - |p_t|)";
    if (-mg.module > amount) amount = -mg.module, bound = "module (f_max - |p|)";
    // An open contact carries no force: its normal margin speaks for the separation check.
    if (c.separated()) {
      if (!may_separate_[j]) Record(CheckKind::kSeparation, d->time, name, "separated", std::abs(c.deflection()(2)), "m");
    } else if (bound) {
      Record(CheckKind::kContactBound, d->time, name, bound, amount, "N");
    }
    if (c.slipping() && !may_slip_[j]) {
      Record(CheckKind::kSlip, d->time, name, "slipping", std::hypot(c.force()(0), c.force()(1)), "N");
    }
  }
  for (int h = 0; h < plant_.num_tendons(); ++h) {
    const TendonMargins& mg = monitor.tendons()[h];
    const char* bound = nullptr;
    double amount = kRoundOff;
    if (-mg.lower > amount) amount = -mg.lower, bound = "lower (t - t_min)";
    if (-mg.upper > amount) amount = -mg.upper, bound = "upper (t_max - t)";
    if (bound) Record(CheckKind::kTendonBound, d->time, plant_.tendon(d, h).constants->config.name, bound, amount, "N");
  }
}

void RunChecks::ObserveUpdate(const ControlReport& r) {
  static const std::string kObject = "object";
  static const std::string kHand = "hand";
  if (!r.ok) {
    Record(r.issue == ControlIssue::kSingularHand ? CheckKind::kSingularHand : CheckKind::kController, r.time, kHand,
           IssueBound(r.issue), 1.0, "");
    return;
  }
  TrackingSummary& t = tracking_;
  ++t.samples;
  t.final_position = r.position_error;
  t.final_orientation = r.orientation_error;
  if (r.position_error > t.peak_position) t.peak_position = r.position_error, t.peak_position_time = r.time;
  if (r.orientation_error > t.peak_orientation) t.peak_orientation = r.orientation_error, t.peak_orientation_time = r.time;
  sum_position2_ += r.position_error * r.position_error;
  sum_orientation2_ += r.orientation_error * r.orientation_error;
  t.rms_position = std::sqrt(sum_position2_ / t.samples);
  t.rms_orientation = std::sqrt(sum_orientation2_ / t.samples);
  const double dp = r.position_error - settings_.max_position_error;
  const double dr = r.orientation_error - settings_.max_orientation_error;
  if (dp > 0.0) Record(CheckKind::kTracking, r.time, kObject, "position error (max_position_error)", dp, "m");
  if (dr > 0.0) Record(CheckKind::kTracking, r.time, kObject, "orientation error (max_orientation_error_deg)", dr, "rad");
}

void RunChecks::ObserveDivergence(double time) {
  Record(CheckKind::kDiverged, time, "", "non-finite state (MuJoCo reset the simulation)", 1.0, "");
}

bool RunChecks::passed() const {
  return std::all_of(outcomes_.begin(), outcomes_.end(), [](const CheckOutcome& o) { return o.count == 0; });
}

std::vector<const CheckOutcome*> RunChecks::failures() const {
  std::vector<const CheckOutcome*> out;
  for (const CheckOutcome& o : outcomes_) {
    if (o.count > 0) out.push_back(&o);
  }
  std::stable_sort(out.begin(), out.end(),
                   [](const CheckOutcome* a, const CheckOutcome* b) { return a->first.time < b->first.time; });
  return out;
}

}  // namespace biomorph
