#include "plugin/mujoco/query.h"

#include "plugin/mujoco/state_layout.h"

namespace biomorph {

using namespace layout;

Eigen::Map<const Vec5> ContactView::eta() const { return Eigen::Map<const Vec5>(fields + kEta); }
Eigen::Map<const Vec5> ContactView::eta_dot() const {
  return Eigen::Map<const Vec5>(fields + kEtaDot);
}
Eigen::Map<const Vec3> ContactView::origin() const {
  return Eigen::Map<const Vec3>(fields + kFrameOrigin);
}
Eigen::Map<const RowMajorMatrix3> ContactView::rotation() const {
  return Eigen::Map<const RowMajorMatrix3>(fields + kFrameRotation);
}
Eigen::Map<const Vec6> ContactView::force() const {
  return Eigen::Map<const Vec6>(fields + kForce);
}
Eigen::Map<const Vec6> ContactView::deflection() const {
  return Eigen::Map<const Vec6>(fields + kDeflection);
}

bool ContactView::separated() const { return fields[kSeparated] != 0.0; }
bool ContactView::slipping() const { return fields[kSlipping] != 0.0; }
int ContactView::status() const { return static_cast<int>(fields[kStatus]); }
double ContactView::energy() const { return fields[kEnergy]; }

ContactCoordinates ContactView::coordinates() const {
  ContactCoordinates c;
  c.alpha_f = eta().head<2>();
  c.alpha_o = eta().segment<2>(2);
  c.psi = eta()(4);
  return c;
}

RigidTransform ContactView::X_W_C() const {
  RigidTransform X = RigidTransform::Identity();
  X.linear() = rotation();
  X.translation() = origin();
  return X;
}

double TendonView::length() const { return fields[kLength]; }
double TendonView::stretch() const { return fields[kStretch]; }
double TendonView::tension() const { return fields[kTension]; }
double TendonView::energy() const { return fields[kTendonEnergy]; }

ContactView GetContact(const PluginInstance& instance, const mjData* d, int index) {
  const mjtNum* s = d->userdata + ContactOffset(index);
  return ContactView{&instance.contacts.at(index), s};
}

TendonView GetTendon(const PluginInstance& instance, const mjData* d, int index) {
  const int nc = static_cast<int>(instance.contacts.size());
  return TendonView{&instance.tendons.at(index), d->userdata + TendonOffset(nc, index)};
}

double PotentialEnergy(const PluginInstance& instance, const mjData* d) {
  double energy = 0.0;
  const int nc = static_cast<int>(instance.contacts.size());
  for (int k = 0; k < nc; ++k) energy += d->userdata[ContactOffset(k) + kEnergy];
  for (size_t j = 0; j < instance.tendons.size(); ++j) {
    energy += d->userdata[TendonOffset(nc, static_cast<int>(j)) + kTendonEnergy];
  }
  return energy;
}

bool StateInitialized(const mjData* d) { return d->userdata && d->userdata[kHeaderMagic] == kMagic; }

}  // namespace biomorph
