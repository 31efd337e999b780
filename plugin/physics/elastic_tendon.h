// The elastic, tension-only tendon (thesis 2.5.2, eqs. 2.28-2.31).
//
// A tendon of current length L whose end is displaced by its motor by q (rest length L0 + q;
// q > 0 pays the tendon out, eq. 2.29 sign) has the stretch s = L - L0 - q and the tension
//   t = max(0, k_t s + d_t L' + t^)                                              (eq. 2.31)
// with the preload t^ (tension at zero stretch) and the project's optional damping d_t acting on
// the length rate L' (MuJoCo's ten_velocity; the motor speed is not known to the law).
// A tendon never pushes. Its generalized force is -ten_J^T t (ten_J = dL/dq, MuJoCo).
// The elastic potential is V(s) = integral of max(0, k_t sigma + t^) d sigma, zero when slack:
//   k_t > 0: V = 1/2 k_t (s - s*)^2 for s > s* = -t^/k_t, else 0;
//   k_t = 0: V = max(t^, 0) s (a constant pull).
// With d_t >= 0 the total mechanical energy can only decrease through the tendon.
#pragma once

namespace biomorph {

struct ElasticTendonParameters {
  double stiffness = 0.0;    // k_t (N/m)
  double rest_length = 0.0;  // L0 (m)
  double preload = 0.0;      // t^ (N)
  double damping = 0.0;      // d_t (N s/m)
};

struct ElasticTendonResult {
  double stretch = 0.0;  // s = L - L0 - q (m)
  double tension = 0.0;  // t >= 0 (N)
  double energy = 0.0;   // V(s) (J)
};

ElasticTendonResult EvaluateElasticTendon(const ElasticTendonParameters& parameters,
                                          double length, double length_rate,
                                          double motor_displacement);

}  // namespace biomorph
