// Random hands for the force distribution's tests: the block-arrow structure of a hand's
// contact and tendon maps, with random entries.
#pragma once

#include <cmath>
#include <random>
#include <vector>

#include <Eigen/Core>

namespace biomorph::testing {

// Random hands: fingers of `bones` free bodies in a chain from a fixed palm to an object (the first
// six coordinates), each joint a 5-component contact, each fingertip a 4-component one, and
// `tendons` tendons per finger over the first 1..bones bones (over all of them: to_tip); entries random on the coordinates a
// row touches. The fingers couple only through the object.
struct RandomHand {
  Eigen::MatrixXd G, T, K, Kt, Gamma;
  int nv = 0;
};
inline RandomHand MakeRandomHand(std::mt19937& rng, int fingers, int bones, int tendons, bool to_tip = false) {
  std::normal_distribution<double> normal;
  RandomHand hand;
  hand.nv = 6 + 6 * fingers * bones;
  std::vector<std::vector<int>> touched;  // per row: the bodies it touches (0: the object)
  std::vector<int> components;
  for (int f = 0; f < fingers; ++f) {
    const int first = 1 + f * bones;
    for (int b = 0; b < bones; ++b) {  // the joint proximal to bone b
      for (int k = 0; k < 5; ++k) touched.push_back(b == 0 ? std::vector<int>{first} : std::vector<int>{first + b - 1, first + b});
    }
    for (int k = 0; k < 4; ++k) touched.push_back({first + bones - 1, 0});
  }
  const int s = static_cast<int>(touched.size());
  for (int f = 0; f < fingers; ++f) {
    for (int t = 0; t < tendons; ++t) {
      std::vector<int> bodies;
      for (int b = 0; b <= (to_tip ? bones - 1 : t % bones); ++b) bodies.push_back(1 + f * bones + b);
      touched.push_back(bodies);
    }
  }
  const int m = static_cast<int>(touched.size()), r = m - s;
  Eigen::MatrixXd Gbar = Eigen::MatrixXd::Zero(hand.nv, m);
  for (int i = 0; i < m; ++i) {
    for (int body : touched[i]) {
      for (int k = 0; k < 6; ++k) Gbar(6 * body + k, i) = normal(rng);
    }
  }
  hand.G = Gbar.leftCols(s);
  hand.T = Gbar.rightCols(r);
  hand.K = Eigen::MatrixXd::Zero(s, s);
  for (int i = 0; i < s; ++i) hand.K(i, i) = 1e3 * (1.0 + std::abs(normal(rng)));
  hand.Kt = Eigen::MatrixXd::Zero(r, r);
  for (int i = 0; i < r; ++i) hand.Kt(i, i) = 1e4 * (1.0 + std::abs(normal(rng)));
  hand.Gamma = Eigen::MatrixXd::Identity(r, r);
  return hand;
}

}  // namespace biomorph::testing
