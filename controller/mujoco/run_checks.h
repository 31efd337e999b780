// The verdict of a simulated run: the checks a run must pass, observed step by step, each with its
// first and its worst violation. What `biomorph simulate` prints, writes to summary.json and turns
// into its exit code (README.md, "Command line").
//
//   contact_bound   a contact's plant force outside its bounds: p_n < f_min, |p| > f_max or
//                   |p_t| > mu p_n (the PlantMonitor margins, N)
//   tendon_bound    a tension outside [t_min, t_max] (N)
//   separation      a contact open (separated) that the controller element does not allow to
//                   (allow_separation); amount: the normal deflection (m)
//   slip            a contact slipping that is not allowed to (allow_slip); amount: |p_t| (N)
//   tracking        the object's position or orientation error beyond max_position_error (m) or
//                   max_orientation_error_deg (rad here), at a control update
//   singular_hand   an update found the hand singular (A_h, or Gbar rank deficient)
//   controller      an update failed for another reason (a singular chart point, a non-finite request)
//   diverged        the state became non-finite (MuJoCo reset it)
//
// The plant bounds are the controller's (chapter 3): without a controller only `diverged` applies.
// A plant bound counts as violated by more than 1e-9 N (round-off: a slipping contact's force sits on
// its cone).
#pragma once

#include <array>
#include <string>
#include <vector>

#include <mujoco/mujoco.h>

#include "controller/mujoco/control_update.h"
#include "controller/mujoco/controller_settings.h"
#include "controller/mujoco/plant_monitor.h"

namespace biomorph {

enum class CheckKind {
  kContactBound,
  kTendonBound,
  kSeparation,
  kSlip,
  kTracking,
  kSingularHand,
  kController,
  kDiverged,
};
inline constexpr int kNumCheckKinds = 8;
const char* ToString(CheckKind kind);

struct Violation {
  double time = 0.0;    // s
  std::string element;  // the contact, tendon or object ("" for the state as a whole)
  std::string bound;    // which bound, e.g. "friction (mu p_n - |p_t|)"
  double amount = 0.0;  // how far beyond the bound, in `unit` (> 0)
  std::string unit;     // "N", "m", "rad", "" for an event
};

struct CheckOutcome {
  CheckKind kind = CheckKind::kDiverged;
  long count = 0;   // violating observations (steps, or control updates for tracking and failures)
  Violation first, worst;
};

// Peak and RMS of the tracking error over the control updates that succeeded.
struct TrackingSummary {
  int samples = 0;
  double peak_position = 0.0, peak_position_time = 0.0;        // m, s
  double peak_orientation = 0.0, peak_orientation_time = 0.0;  // rad, s
  double rms_position = 0.0, rms_orientation = 0.0;            // m, rad
  double final_position = 0.0, final_orientation = 0.0;        // m, rad: at the last update
};

class RunChecks {
 public:
  // `controlled`: a controller runs (the plant bounds and its checks apply); `settings` gives the
  // tolerances and the contacts allowed to separate or slip (ignored without a controller).
  RunChecks(const mjModel* m, const mjData* d, bool controlled, const VerdictSettings& settings);

  // After every step, with the monitor that has just observed d.
  void ObserveStep(const mjData* d, const PlantMonitor& monitor);
  // After every control update that ran (report().attempts changed).
  void ObserveUpdate(const ControlReport& report);
  // The step from `time` on diverged.
  void ObserveDivergence(double time);

  bool passed() const;
  // The failed checks, the earliest first violation first.
  std::vector<const CheckOutcome*> failures() const;
  const TrackingSummary& tracking() const { return tracking_; }
  const VerdictSettings& settings() const { return settings_; }
  bool controlled() const { return controlled_; }

 private:
  void Record(CheckKind kind, double time, const std::string& element, const char* bound, double amount,
              const char* unit);

  Plant plant_;
  bool controlled_;
  VerdictSettings settings_;
  std::vector<char> may_separate_, may_slip_;  // per contact (plant order)
  std::array<CheckOutcome, kNumCheckKinds> outcomes_;
  TrackingSummary tracking_;
  double sum_position2_ = 0.0, sum_orientation2_ = 0.0;
};

}  // namespace biomorph
