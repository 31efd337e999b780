// A MuJoCo spatial tendon through sites, computed from the sites' world positions alone, without
// MuJoCo's tendon results (ten_length, ten_J): its length, the sum of the straight segments
// between consecutive sites, and the generalized force of a tension t, the pulls t u on every site
// along the unit vectors u toward its neighbours on the path, mapped through MuJoCo's point
// Jacobians (mj_applyFT). That force is -ten_J^T t (the tendon's virtual work: dL = sum over the
// segments of u . (dp_next - dp_previous)).
#pragma once

#include <vector>

#include <Eigen/Core>
#include <mujoco/mujoco.h>

namespace biomorph::test {

// The sites of `tendon` in path order; empty if its path has anything but sites.
inline std::vector<int> TendonSites(const mjModel* m, int tendon) {
  std::vector<int> sites;
  for (int w = m->tendon_adr[tendon]; w < m->tendon_adr[tendon] + m->tendon_num[tendon]; ++w) {
    if (m->wrap_type[w] != mjWRAP_SITE) return {};
    sites.push_back(m->wrap_objid[w]);
  }
  return sites;
}

inline Eigen::Vector3d SitePosition(const mjData* d, int site) {
  return Eigen::Vector3d(d->site_xpos[3 * site], d->site_xpos[3 * site + 1], d->site_xpos[3 * site + 2]);
}

// The length of the site path at d's kinematics (mj_kinematics or mj_forward has run).
inline double SitePathLength(const mjModel* m, const mjData* d, int tendon) {
  const std::vector<int> sites = TendonSites(m, tendon);
  double length = 0.0;
  for (size_t i = 1; i < sites.size(); ++i) length += (SitePosition(d, sites[i]) - SitePosition(d, sites[i - 1])).norm();
  return length;
}

// qfrc += the generalized force of `tension` along the site path of `tendon` (nv entries).
inline void AddSitePathForce(const mjModel* m, mjData* d, int tendon, double tension, mjtNum* qfrc) {
  const std::vector<int> sites = TendonSites(m, tendon);
  for (size_t i = 0; i < sites.size(); ++i) {
    const Eigen::Vector3d p = SitePosition(d, sites[i]);
    Eigen::Vector3d pull = Eigen::Vector3d::Zero();
    if (i > 0) pull += (SitePosition(d, sites[i - 1]) - p).normalized();
    if (i + 1 < sites.size()) pull += (SitePosition(d, sites[i + 1]) - p).normalized();
    const mjtNum force[3] = {tension * pull(0), tension * pull(1), tension * pull(2)};
    const mjtNum point[3] = {p(0), p(1), p(2)};
    mj_applyFT(m, d, force, nullptr, point, m->site_bodyid[sites[i]], qfrc);
  }
}

}  // namespace biomorph::test
