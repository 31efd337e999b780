// See distribution_status.h.
#include "controller/distribution/distribution_status.h"

#include <sstream>

namespace biomorph {

const char* ToString(DistributionCode code) {
  switch (code) {
    case DistributionCode::kOk: return "ok";
    case DistributionCode::kNotReady: return "not ready";
    case DistributionCode::kSizeMismatch: return "size mismatch";
    case DistributionCode::kNonFinite: return "non-finite input";
    case DistributionCode::kNotSymmetric: return "stiffness not symmetric";
    case DistributionCode::kNotPositiveDefinite: return "stiffness not positive definite";
    case DistributionCode::kGbarRankDeficient: return "Gbar rank deficient";
    case DistributionCode::kIllConditioned: return "Gbar Kbar Gbar^T ill-conditioned";
  }
  return "unknown";
}

std::string DistributionStatus::Describe() const {
  std::ostringstream out;
  out.precision(17);
  out << "force distribution: ";
  switch (code) {
    case DistributionCode::kOk:
      out << "ok";
      break;
    case DistributionCode::kNotReady:
      out << "no valid Update (call Update with well-posed G, T, K, Kt, Gamma first)";
      break;
    case DistributionCode::kSizeMismatch:
      out << "input '" << input << "' is " << rows << " x " << cols << ", expected "
          << expected_rows << " x " << expected_cols;
      break;
    case DistributionCode::kNonFinite:
      out << "input '" << input << "' has the non-finite entry " << value << " at (" << row
          << ", " << col << ")";
      break;
    case DistributionCode::kNotSymmetric:
      out << "stiffness '" << input << "' is not symmetric at (" << row << ", " << col << ")";
      break;
    case DistributionCode::kNotPositiveDefinite:
      out << "stiffness '" << input << "' is not positive definite";
      break;
    case DistributionCode::kGbarRankDeficient:
      out << "Gbar = [G T] has rank " << rank << " < nv = " << required_rank << " ("
          << (required_rank - rank)
          << " unresisted motion(s), wrenches along them cannot be produced";
      if (unresisted_coordinate >= 0) {
        out << "; the first mostly moves generalized coordinate " << unresisted_coordinate
            << ", body " << unresisted_coordinate / 6;
      }
      out << ")";
      break;
    case DistributionCode::kIllConditioned:
      out << "Gbar Kbar Gbar^T is numerically singular (Cholesky failed)";
      break;
  }
  return out.str();
}

}  // namespace biomorph
