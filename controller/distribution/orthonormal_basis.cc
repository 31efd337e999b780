// See orthonormal_basis.h.
#include "controller/distribution/orthonormal_basis.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace biomorph {

void OrthonormalBasis::Resize(Eigen::Index rows, Eigen::Index cols) {
  if (rows < 0 || cols < 0) throw std::invalid_argument("OrthonormalBasis: negative size");
  rows_ = rows;
  cols_ = cols;
  rank_ = 0;
  qr_ = Eigen::ColPivHouseholderQR<Eigen::MatrixXd>(rows, cols);
  Q_ = Eigen::MatrixXd::Identity(rows, rows);
  work_.setZero(std::max<Eigen::Index>(rows, 1));
}

void OrthonormalBasis::Compute(const Eigen::Ref<const Eigen::MatrixXd>& A, double tolerance,
                               bool form_q, double reference) {
  if (A.rows() != rows_ || A.cols() != cols_) {
    throw std::invalid_argument("OrthonormalBasis::Compute: matrix is " + std::to_string(A.rows()) +
                                " x " + std::to_string(A.cols()) + ", sized for " +
                                std::to_string(rows_) + " x " + std::to_string(cols_));
  }
  const Eigen::Index length = std::min(rows_, cols_);
  rank_ = 0;
  if (length == 0) {
    if (form_q) Q_.setIdentity();
    return;
  }
  qr_.compute(A);
  const auto& R = qr_.matrixQR();
  const double scale = std::max(std::abs(R(0, 0)), reference);
  if (scale > 0.0 && std::isfinite(scale)) {
    for (Eigen::Index k = 0; k < length; ++k) {
      if (std::abs(R(k, k)) > tolerance * scale) ++rank_;
    }
  }
  if (!form_q) return;
  // Q = H_0 H_1 ... H_{length-1}: apply the reflectors to I from the last one; H_k only touches
  // rows and columns k.. of the partial product, which is the identity outside that corner.
  Q_.setIdentity();
  for (Eigen::Index k = length - 1; k >= 0; --k) {
    const Eigen::Index n = rows_ - k;
    Q_.bottomRightCorner(n, n).applyHouseholderOnTheLeft(R.col(k).tail(n - 1),
                                                         qr_.hCoeffs().coeff(k), work_.data());
  }
}

}  // namespace biomorph
