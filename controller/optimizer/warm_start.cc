// See warm_start.h.
#include "controller/optimizer/warm_start.h"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace biomorph {

InternalForceHistory::InternalForceHistory(Eigen::Index size) : size_(size) {
  for (Eigen::VectorXd& sample : samples_) sample.setZero(size);
}

void InternalForceHistory::Push(const Eigen::Ref<const Eigen::VectorXd>& f) {
  if (f.size() != size_) {
    throw std::invalid_argument("InternalForceHistory::Push: " + std::to_string(f.size()) + " forces, sized for " +
                                std::to_string(size_));
  }
  latest_ = (latest_ + 1) % kSlots;
  samples_[latest_] = f;
  if (count_ < kSlots) ++count_;
}

void InternalForceHistory::Predict(int order, Eigen::Ref<Eigen::VectorXd> out) const {
  if (order < 0 || order > kMaxOrder) {
    throw std::invalid_argument("InternalForceHistory::Predict: order " + std::to_string(order) + " (0 to " +
                                std::to_string(kMaxOrder) + ")");
  }
  if (out.size() != size_) {
    throw std::invalid_argument("InternalForceHistory::Predict: " + std::to_string(out.size()) +
                                " entries, sized for " + std::to_string(size_));
  }
  if (count_ == 0) {
    out.setZero();
    return;
  }
  switch (std::min(order, count_ - 1)) {
    case 0:
      out = Sample(0);
      break;
    case 1:
      out = 2.0 * Sample(0) - Sample(1);
      break;
    default:
      out = 3.0 * (Sample(0) - Sample(1)) + Sample(2);
      break;
  }
}

}  // namespace biomorph
