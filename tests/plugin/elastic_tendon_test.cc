// The tension-only elastic tendon (eqs. 2.28-2.31).
#include "plugin/physics/elastic_tendon.h"

#include <gtest/gtest.h>

namespace biomorph {
namespace {

TEST(ElasticTendon, TensionFollowsTheStretchAndNeverPushes) {
  ElasticTendonParameters p;
  p.stiffness = 500.0;
  p.rest_length = 0.05;
  const ElasticTendonResult taut = EvaluateElasticTendon(p, 0.052, 0.0, 0.0);
  EXPECT_NEAR(taut.stretch, 0.002, 1e-15);
  EXPECT_NEAR(taut.tension, 1.0, 1e-12);
  const ElasticTendonResult slack = EvaluateElasticTendon(p, 0.049, 0.0, 0.0);
  EXPECT_EQ(slack.tension, 0.0);
  EXPECT_EQ(slack.energy, 0.0);
  // The motor pays out q: the rest length becomes L0 + q (eq. 2.29).
  const ElasticTendonResult paid = EvaluateElasticTendon(p, 0.052, 0.0, 0.001);
  EXPECT_NEAR(paid.stretch, 0.001, 1e-15);
  EXPECT_NEAR(paid.tension, 0.5, 1e-12);
  const ElasticTendonResult pulled = EvaluateElasticTendon(p, 0.052, 0.0, -0.001);
  EXPECT_NEAR(pulled.tension, 1.5, 1e-12);
}

TEST(ElasticTendon, PreloadAndDamping) {
  ElasticTendonParameters p;
  p.stiffness = 200.0;
  p.rest_length = 0.1;
  p.preload = 2.0;
  p.damping = 3.0;
  EXPECT_NEAR(EvaluateElasticTendon(p, 0.1, 0.0, 0.0).tension, 2.0, 1e-12);
  EXPECT_NEAR(EvaluateElasticTendon(p, 0.1, 0.1, 0.0).tension, 2.3, 1e-12);
  EXPECT_EQ(EvaluateElasticTendon(p, 0.1, -1.0, 0.0).tension, 0.0);  // never negative
  EXPECT_EQ(EvaluateElasticTendon(p, 0.09, 0.0, 0.0).tension, 0.0);  // slack beyond the preload
}

TEST(ElasticTendonEnergy, DerivativeIsTheElasticTension) {
  for (double preload : {0.0, 1.5, -0.5}) {
    ElasticTendonParameters p;
    p.stiffness = 300.0;
    p.rest_length = 0.04;
    p.preload = preload;
    for (double L = 0.035; L < 0.046; L += 0.0007) {
      const double h = 1e-8;
      const double dV = (EvaluateElasticTendon(p, L + h, 0.0, 0.0).energy -
                         EvaluateElasticTendon(p, L - h, 0.0, 0.0).energy) /
                        (2 * h);
      EXPECT_NEAR(dV, EvaluateElasticTendon(p, L, 0.0, 0.0).tension, 1e-5) << L;
    }
  }
  // k_t = 0: a constant pull t^ with the potential t^ s.
  ElasticTendonParameters constant;
  constant.rest_length = 0.04;
  constant.preload = 2.0;
  const double dV = (EvaluateElasticTendon(constant, 0.05 + 1e-6, 0.0, 0.0).energy -
                     EvaluateElasticTendon(constant, 0.05 - 1e-6, 0.0, 0.0).energy) /
                    2e-6;
  EXPECT_NEAR(dV, 2.0, 1e-8);
}

}  // namespace
}  // namespace biomorph
