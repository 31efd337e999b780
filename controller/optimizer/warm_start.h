// The optimizer's warm start from the internal forces of the last control updates: their
// polynomial extrapolation to the next update.
//
// The updates come at a constant period, and the internal forces the barrier optimizer chooses
// change smoothly with the grasp, so the polynomial through the last few of them, evaluated one
// period ahead, lands much nearer the next minimiser than the last one does: with samples f_0 (the
// latest), f_1, f_2 one period apart, order 1 takes 2 f_0 - f_1 and order 2 3 f_0 - 3 f_1 + f_2
// (Newton's backward differences), exact for forces polynomial in time of that degree. The forces
// are held in the force space (s + r: the contacts' components, then the tendons'), not in the
// internal coordinates y, because the basis of the internal forces turns from one update to the
// next; the caller projects the prediction onto this update's basis.
//
// Sized once (allocates); Push, Predict, Interrupt and Clear never allocate.
#pragma once

#include <array>

#include <Eigen/Core>

namespace biomorph {

class InternalForceHistory {
 public:
  static constexpr int kMaxOrder = 2;

  explicit InternalForceHistory(Eigen::Index size = 0);

  Eigen::Index size() const { return size_; }
  // The samples held (0 to kMaxOrder + 1), all one period apart, the latest last pushed.
  int count() const { return count_; }

  // The internal forces of an update one period after the last pushed (size() entries).
  void Push(const Eigen::Ref<const Eigen::VectorXd>& f);
  // Into out (size() entries): the extrapolation of the given order (0 to kMaxOrder) one period
  // past the latest sample, or of the highest order the samples allow (count() - 1) when fewer are
  // held; zero when none is. Throws std::invalid_argument for an order outside 0..kMaxOrder.
  void Predict(int order, Eigen::Ref<Eigen::VectorXd> out) const;
  // A break in the period (an update that chose no forces): only the latest sample is kept, so the
  // next predictions start again from it.
  void Interrupt() { count_ = count_ > 0 ? 1 : 0; }
  void Clear() { count_ = 0; }

 private:
  const Eigen::VectorXd& Sample(int age) const { return samples_[(latest_ + kSlots - age) % kSlots]; }

  static constexpr int kSlots = kMaxOrder + 1;
  Eigen::Index size_ = 0;
  std::array<Eigen::VectorXd, kSlots> samples_;
  int latest_ = 0;  // slot of the latest sample
  int count_ = 0;
};

}  // namespace biomorph
