// Test helper: the max-min margin max_y min_k -s_k(y) of a barrier problem, computed independently
// of controller/optimizer (which maximises t over (y, t) with cone barriers): here the largest
// constraint value max_k s_k(y) is smoothed by log-sum-exp,
//   F_mu(y) = mu log sum_k exp(s_k(y) / mu),   max_k s_k <= F_mu <= max_k s_k + mu log n,
// and F_mu is minimised over y alone by damped Newton for mu = 1, 1/4, ... down to 1e-8 N, each
// from the previous minimiser. Then -max_k s_k(y_mu) is within mu log n of the max-min margin and
// never above it. The friction constraint alpha |p| + beta |m| - p_n is split into its two smooth
// pieces alpha |p| +- beta m - p_n, so every term is c + a^T y + k |B y + b| (k >= 0).
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include "controller/optimizer/barrier_problem.h"

namespace biomorph {
namespace testing {

struct MaxMinTerm {
  double c = 0.0;
  Eigen::VectorXd a;                  // e
  double k = 0.0;                     // coefficient of the norm (0: no norm)
  Eigen::Matrix<double, 3, Eigen::Dynamic> B;  // 3 x e
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
};

// The constraint terms of the problem (the weights only switch terms on and off, as in the
// optimizer's margins).
inline std::vector<MaxMinTerm> MaxMinTerms(const BarrierProblem& P) {
  const int e = P.num_internal();
  std::vector<MaxMinTerm> terms;
  auto term = [e]() {
    MaxMinTerm t;
    t.a = Eigen::VectorXd::Zero(e);
    t.B = Eigen::MatrixXd::Zero(3, e);
    return t;
  };
  for (int j = 0; j < P.num_contacts(); ++j) {
    const ContactLimits& L = P.contact_limits(j);
    const Eigen::MatrixXd Ep_j = P.Ep().middleRows(3 * j, 3);
    const Eigen::Vector3d p0_j = P.p0().segment<3>(3 * j);
    if (L.weight_max > 0 && std::isfinite(L.f_max)) {  // |p| - f_max
      MaxMinTerm t = term();
      t.c = -L.f_max;
      t.k = 1.0;
      t.B = Ep_j;
      t.b = p0_j;
      terms.push_back(t);
    }
    if (L.weight_min > 0 && std::isfinite(L.f_min)) {  // f_min - p_n
      MaxMinTerm t = term();
      t.c = L.f_min - p0_j.z();
      t.a = -Ep_j.row(2).transpose();
      terms.push_back(t);
    }
    if (L.weight_friction > 0) {  // alpha |p| +- beta m - p_n
      const double alpha = 1.0 / std::sqrt(1.0 + L.mu * L.mu);
      for (double sign : {1.0, -1.0}) {
        MaxMinTerm t = term();
        t.c = sign * L.beta * P.m0()(j) - p0_j.z();
        t.a = sign * L.beta * P.Em().row(j).transpose() - Ep_j.row(2).transpose();
        t.k = alpha;
        t.B = Ep_j;
        t.b = p0_j;
        terms.push_back(t);
        if (L.beta == 0.0) break;
      }
    }
  }
  for (int h = 0; h < P.num_tendons(); ++h) {
    const TendonLimits& L = P.tendon_limits(h);
    if (L.weight_max > 0 && std::isfinite(L.t_max)) {
      MaxMinTerm t = term();
      t.c = P.t0()(h) - L.t_max;
      t.a = P.Et().row(h).transpose();
      terms.push_back(t);
    }
    if (L.weight_min > 0 && std::isfinite(L.t_min)) {
      MaxMinTerm t = term();
      t.c = L.t_min - P.t0()(h);
      t.a = -P.Et().row(h).transpose();
      terms.push_back(t);
    }
  }
  return terms;
}

inline double TermValue(const MaxMinTerm& t, const Eigen::VectorXd& y) {
  double value = t.c + t.a.dot(y);
  if (t.k > 0) value += t.k * (t.B * y + t.b).norm();
  return value;
}

// F_mu at y; with gradient and Hessian when both pointers are given.
inline double SmoothMax(const std::vector<MaxMinTerm>& terms, const Eigen::VectorXd& y, double mu,
                        Eigen::VectorXd* grad = nullptr, Eigen::MatrixXd* hess = nullptr) {
  const int e = static_cast<int>(y.size());
  std::vector<double> values(terms.size());
  double largest = -std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < terms.size(); ++i) {
    values[i] = TermValue(terms[i], y);
    largest = std::max(largest, values[i]);
  }
  double sum = 0.0;
  for (double v : values) sum += std::exp((v - largest) / mu);
  const double F = largest + mu * std::log(sum);
  if (grad == nullptr || hess == nullptr) return F;
  grad->setZero(e);
  hess->setZero(e, e);
  Eigen::MatrixXd outer = Eigen::MatrixXd::Zero(e, e);
  for (size_t i = 0; i < terms.size(); ++i) {
    const MaxMinTerm& t = terms[i];
    const double pi = std::exp((values[i] - largest) / mu) / sum;  // softmax weight
    Eigen::VectorXd g = t.a;
    if (t.k > 0) {
      const Eigen::Vector3d w = t.B * y + t.b;
      const double n = w.norm();
      g += t.k * t.B.transpose() * (w / n);
      const Eigen::Matrix3d P = (Eigen::Matrix3d::Identity() - w * w.transpose() / (n * n)) / n;
      *hess += pi * t.k * t.B.transpose() * P * t.B;
    }
    *grad += pi * g;
    outer += pi * g * g.transpose();
  }
  *hess += (outer - *grad * grad->transpose()) / mu;
  return F;
}

struct MaxMin {
  double margin;       // -max_k s_k(y): a lower bound of the max-min margin, within tolerance
  double tolerance;    // mu log n of the last stage
  Eigen::VectorXd y;
};

inline MaxMin ReferenceMaxMin(const BarrierProblem& P, Eigen::VectorXd y) {
  const std::vector<MaxMinTerm> terms = MaxMinTerms(P);
  double mu = 1.0;
  Eigen::VectorXd grad, step;
  Eigen::MatrixXd hess;
  for (; mu >= 1e-8; mu *= 0.25) {
    for (int it = 0; it < 200; ++it) {
      const double F = SmoothMax(terms, y, mu, &grad, &hess);
      const double ridge = 1e-13 * std::max(1.0, hess.diagonal().maxCoeff());
      hess.diagonal().array() += ridge;
      step = -hess.ldlt().solve(grad);
      const double decrement = -grad.dot(step);
      if (!(decrement > 1e-4 * mu)) break;  // F_mu within 1e-4 mu of its minimum
      double a = 1.0;
      while (a > 1e-12 && SmoothMax(terms, y + a * step, mu) > F - 0.25 * a * decrement) a *= 0.5;
      if (a <= 1e-12) break;
      y += a * step;
    }
  }
  double largest = -std::numeric_limits<double>::infinity();
  for (const MaxMinTerm& t : terms) largest = std::max(largest, TermValue(t, y));
  return {-largest, 4.0 * mu * std::log(static_cast<double>(terms.size())), y};
}

}  // namespace testing
}  // namespace biomorph
