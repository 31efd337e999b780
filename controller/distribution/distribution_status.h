// The outcome of a force-distribution computation (thesis 2.7): ok, or which input is unusable and
// why. A plain value with no allocation; Describe() builds the human-readable message on demand.
#pragma once

#include <string>

#include <Eigen/Core>

namespace biomorph {

enum class DistributionCode {
  kOk = 0,
  kNotReady,             // no successful Update yet (or the last one failed): nothing to use
  kSizeMismatch,         // an input has the wrong shape (rows x cols vs expected)
  kNonFinite,            // an input has a NaN or infinite entry (at row, col)
  kNotSymmetric,         // K or Kt not symmetric (first offending entry at row, col)
  kNotPositiveDefinite,  // K or Kt not positive definite (Cholesky failed)
  kGbarRankDeficient,    // Gbar = [G T] has rank < nv: some motion is resisted by no contact
                         // and no tendon, so some wrenches FB cannot be produced (eq. 2.32)
  kIllConditioned,       // Gbar Kbar Gbar^T numerically singular although Gbar passed the rank test
};

const char* ToString(DistributionCode code);

struct DistributionStatus {
  DistributionCode code = DistributionCode::kOk;
  const char* input = "";  // "G", "T", "K", "Kt", "Gamma", "FB", "fbar_hat", "y", "fbar" (static)
  Eigen::Index rows = 0, cols = 0;                    // kSizeMismatch: the shape received
  Eigen::Index expected_rows = 0, expected_cols = 0;  // kSizeMismatch: the shape required
  Eigen::Index row = -1, col = -1;                    // kNonFinite, kNotSymmetric: the entry
  double value = 0.0;                                 // kNonFinite: the value found there
  Eigen::Index rank = 0, required_rank = 0;           // kGbarRankDeficient: rank(Gbar) and nv
  // kGbarRankDeficient: the generalized coordinate with the largest component in the first
  // unresisted motion (a motion u with Gbar^T u = 0, each coordinate scaled by its own stiffness
  // so that units do not matter); coordinate / 6 is the body for a system of free bodies.
  Eigen::Index unresisted_coordinate = -1;

  bool ok() const { return code == DistributionCode::kOk; }
  // E.g. "force distribution: Gbar = [G T] has rank 10 < nv = 12 (2 unresisted motion(s); the
  // first mostly moves generalized coordinate 7, body 1)".
  std::string Describe() const;
};

}  // namespace biomorph
