#include "plugin/physics/elastic_tendon.h"

#include <algorithm>

namespace biomorph {

ElasticTendonResult EvaluateElasticTendon(const ElasticTendonParameters& p, double length,
                                          double length_rate, double motor_displacement) {
  ElasticTendonResult r;
  // Eq. 2.29: the stretch is the length change less the motor displacement.
  r.stretch = length - p.rest_length - motor_displacement;
  // Eq. 2.31, tension-only, with damping on the length rate.
  r.tension = std::max(0.0, p.stiffness * r.stretch + p.damping * length_rate + p.preload);
  if (p.stiffness > 0.0) {
    const double slack = -p.preload / p.stiffness;  // stretch where the elastic part vanishes
    const double e = r.stretch - slack;
    r.energy = e > 0.0 ? 0.5 * p.stiffness * e * e : 0.0;
  } else {
    r.energy = std::max(p.preload, 0.0) * r.stretch;
  }
  return r;
}

}  // namespace biomorph
