#include "controller/optimizer/barrier_problem.h"

#include <cmath>
#include <sstream>

namespace biomorph {
namespace {

[[noreturn]] void Reject(const char* element, int index, const char* field, double value,
                         const char* requirement) {
  std::ostringstream message;
  message << "BarrierProblem: " << element;
  if (index >= 0) message << ' ' << index;
  message << ": " << field << " = " << value << " is invalid (" << requirement << ")";
  throw std::invalid_argument(message.str());
}

void CheckWeight(const char* element, int index, const char* field, double weight) {
  if (!std::isfinite(weight) || weight < 0.0) Reject(element, index, field, weight, "finite, >= 0");
}

// Whether the `size` values at `data` are all finite; if not, *index is the first that is not.
// The test is one vectorised sum: x * 0 is 0 for finite x and NaN for an infinite or NaN x, so
// the sum is 0 exactly when every value is finite; only then is the offending index searched.
bool AllFinite(const double* data, Eigen::Index size, int* index) {
  const Eigen::Map<const Eigen::ArrayXd> values(data, size);
  if ((values * 0.0).sum() == 0.0) return true;
  for (Eigen::Index k = 0; k < size; ++k) {
    if (!std::isfinite(data[k])) {
      *index = static_cast<int>(k);
      return false;
    }
  }
  return true;
}

}  // namespace

void BarrierProblem::Resize(int num_contacts, int num_tendons, int num_internal) {
  if (num_contacts < 0) Reject("problem", -1, "num_contacts", num_contacts, ">= 0");
  if (num_tendons < 0) Reject("problem", -1, "num_tendons", num_tendons, ">= 0");
  if (num_internal < 0) Reject("problem", -1, "num_internal", num_internal, ">= 0");
  num_contacts_ = num_contacts;
  num_tendons_ = num_tendons;
  num_internal_ = num_internal;
  p0_.setZero(3 * num_contacts);
  Ep_.setZero(3 * num_contacts, num_internal);
  m0_.setZero(num_contacts);
  Em_.setZero(num_contacts, num_internal);
  t0_.setZero(num_tendons);
  Et_.setZero(num_tendons, num_internal);
  contact_limits_.assign(num_contacts, ContactLimits{});
  tendon_limits_.assign(num_tendons, TendonLimits{});
  contact_columns_.assign(num_contacts, ColumnRange{0, num_internal});
  tendon_columns_.assign(num_tendons, ColumnRange{0, num_internal});
  narrow_ranges_ = 0;
  metric_.setIdentity(num_internal, num_internal);
  has_metric_ = false;
  alpha_.setConstant(num_contacts, 1.0 / std::hypot(1.0, ContactLimits{}.mu));
  kappa_ = kDefaultKappa;
  smoothing_ratio_ = kDefaultSmoothingRatio;
}

void BarrierProblem::SetContactLimits(int j, const ContactLimits& limits) {
  CheckIndex("contact", j, num_contacts_);
  if (std::isnan(limits.f_min) || limits.f_min == std::numeric_limits<double>::infinity())
    Reject("contact", j, "f_min", limits.f_min, "finite or -inf");
  if (std::isnan(limits.f_max) || !(limits.f_max > 0.0))
    Reject("contact", j, "f_max", limits.f_max, "> 0 or +inf");
  if (std::isnan(limits.mu) || limits.mu < 0.0) Reject("contact", j, "mu", limits.mu, ">= 0 or +inf");
  if (!std::isfinite(limits.beta) || limits.beta < 0.0)
    Reject("contact", j, "beta", limits.beta, "finite, >= 0");
  CheckWeight("contact", j, "weight_max", limits.weight_max);
  CheckWeight("contact", j, "weight_min", limits.weight_min);
  CheckWeight("contact", j, "weight_friction", limits.weight_friction);
  contact_limits_[j] = limits;
  // alpha = (1 + mu^2)^(-1/2) (eq. 3.22); written as 1 / hypot(1, mu) so mu = +inf gives 0.
  alpha_(j) = 1.0 / std::hypot(1.0, limits.mu);
}

void BarrierProblem::SetAllContactLimits(const ContactLimits& limits) {
  for (int j = 0; j < num_contacts_; ++j) SetContactLimits(j, limits);
}

void BarrierProblem::SetTendonLimits(int h, const TendonLimits& limits) {
  CheckIndex("tendon", h, num_tendons_);
  if (std::isnan(limits.t_min) || limits.t_min == std::numeric_limits<double>::infinity())
    Reject("tendon", h, "t_min", limits.t_min, "finite or -inf");
  if (std::isnan(limits.t_max) || limits.t_max == -std::numeric_limits<double>::infinity())
    Reject("tendon", h, "t_max", limits.t_max, "finite or +inf");
  CheckWeight("tendon", h, "weight_max", limits.weight_max);
  CheckWeight("tendon", h, "weight_min", limits.weight_min);
  tendon_limits_[h] = limits;
}

void BarrierProblem::SetAllTendonLimits(const TendonLimits& limits) {
  for (int h = 0; h < num_tendons_; ++h) SetTendonLimits(h, limits);
}

void BarrierProblem::SetContactColumns(int j, int begin, int end) {
  CheckIndex("contact", j, num_contacts_);
  SetColumns("contact", j, begin, end, &contact_columns_[j]);
}

void BarrierProblem::SetTendonColumns(int h, int begin, int end) {
  CheckIndex("tendon", h, num_tendons_);
  SetColumns("tendon", h, begin, end, &tendon_columns_[h]);
}

void BarrierProblem::SetColumns(const char* what, int index, int begin, int end, ColumnRange* range) {
  if (!(0 <= begin && begin <= end && end <= num_internal_)) {
    std::ostringstream message;
    message << "BarrierProblem: " << what << ' ' << index << ": columns [" << begin << ", " << end
            << ") are invalid (need 0 <= begin <= end <= " << num_internal_ << ")";
    throw std::invalid_argument(message.str());
  }
  const auto narrow = [this](const ColumnRange& r) { return r.begin != 0 || r.end != num_internal_; };
  narrow_ranges_ -= narrow(*range);
  *range = ColumnRange{begin, end};
  narrow_ranges_ += narrow(*range);
}

void BarrierProblem::set_kappa(double kappa) {
  if (!std::isfinite(kappa) || !(kappa > 0.0)) Reject("problem", -1, "kappa", kappa, "finite, > 0");
  kappa_ = kappa;
}

void BarrierProblem::set_smoothing_ratio(double ratio) {
  if (!std::isfinite(ratio) || !(ratio > 0.0))
    Reject("problem", -1, "smoothing_ratio", ratio, "finite, > 0");
  smoothing_ratio_ = ratio;
}

bool BarrierProblem::DataFinite(const char** field, int* index) const {
  struct Entry {
    const char* name;
    const Eigen::MatrixXd* matrix;
    const Eigen::VectorXd* vector;
  };
  const Entry entries[] = {
      {"contact force offset p0", nullptr, &p0_},   {"contact force matrix Ep", &Ep_, nullptr},
      {"contact moment offset m0", nullptr, &m0_},  {"contact moment matrix Em", &Em_, nullptr},
      {"tendon tension offset t0", nullptr, &t0_},  {"tendon tension matrix Et", &Et_, nullptr},
      {"internal metric gram", &metric_, nullptr},  // (the identity when none is set)
  };
  for (const Entry& entry : entries) {
    const bool finite = entry.matrix ? AllFinite(entry.matrix->data(), entry.matrix->size(), index)
                                     : AllFinite(entry.vector->data(), entry.vector->size(), index);
    if (!finite) {
      *field = entry.name;
      return false;
    }
  }
  return true;
}

void BarrierProblem::CheckSize(const char* what, Eigen::Index rows, Eigen::Index cols,
                               Eigen::Index want_rows, Eigen::Index want_cols) {
  if (rows == want_rows && cols == want_cols) return;
  std::ostringstream message;
  message << "BarrierProblem: " << what << " is " << rows << " x " << cols << ", expected "
          << want_rows << " x " << want_cols;
  throw std::invalid_argument(message.str());
}

void BarrierProblem::CheckIndex(const char* what, int index, int count) {
  if (index >= 0 && index < count) return;
  std::ostringstream message;
  message << "BarrierProblem: " << what << " index " << index << " out of range [0, " << count << ")";
  throw std::invalid_argument(message.str());
}

}  // namespace biomorph
