// The plugin's state in mjData::userdata (mjData owns it: mj_copyData copies it, mj_resetData
// zeroes it, which marks it uninitialised). The model declares <size nuserdata="N"/> with
// N >= RequiredUserdata(m) = kHeaderSize + kContactSize * ncontact + kTendonSize * ntendon; the
// plugin uses the first RequiredUserdata(m) entries, the rest is free for the user.
//
//   header   [0] magic: kMagic once initialised (0 after mj_resetData / a fresh mjData)
//            [1] simulated time of the last integration of the contact coordinates
//            [2] number of contacts, [3] number of tendons (written at initialisation)
//   contact k, at kHeaderSize + k * kContactSize, contacts in the order of the model's
//   biomorph:contact: elements:
//            [0..4]   eta = (alpha_f (u, v), alpha_o (u, v), psi)              (eq. 1.42)
//            [5..9]   eta' (Montana, eqs. 1.46 / 2.7, at the current state)
//            [10..12] world contact frame origin (the application point: midpoint of the
//                     two anchor points)
//            [13..21] world contact frame rotation, row-major like mjData::xmat; its columns
//                     are C_f's axes x, y (tangents) and z (f's normal, pointing into O)
//            [22..27] wrench on O (geom2's body) in the contact frame: f_tx, f_ty,
//                     p_n (normal, compression positive), m_x, m_y (rolling), m_spin; F gets
//                     the opposite
//            [28..33] deflection delta x in the contact frame (3 translation, 3 rotation)
//            [34]     separated (1: unilateral contact open, all forces zero)
//            [35]     slipping (1: Coulomb slip this step)
//            [36]     kinematics status: 0 ok, 1 singular relative curvature,
//                     2 indefinite relative curvature (surfaces interpenetrate), 3 a contact
//                     point left its chart domain (clamped), 4 singular chart or non-finite
//                     state (no force applied); eta' is zero when not 0 or 3
//            [37]     spring potential energy (J)
//   tendon j, at kHeaderSize + ncontact * kContactSize + j * kTendonSize, in the order of the
//   model's biomorph:tendon: elements:
//            [0] length L (m), [1] stretch L - L0 - q (m), [2] tension t (N), [3] energy (J)
#pragma once

namespace biomorph {
namespace layout {

inline constexpr double kMagic = 1.0471975511965976e3;  // arbitrary, unlikely user value

inline constexpr int kHeaderSize = 4;
inline constexpr int kHeaderMagic = 0;
inline constexpr int kHeaderTime = 1;
inline constexpr int kHeaderContacts = 2;
inline constexpr int kHeaderTendons = 3;

inline constexpr int kContactSize = 38;
inline constexpr int kEta = 0;
inline constexpr int kEtaDot = 5;
inline constexpr int kFrameOrigin = 10;
inline constexpr int kFrameRotation = 13;
inline constexpr int kForce = 22;
inline constexpr int kDeflection = 28;
inline constexpr int kSeparated = 34;
inline constexpr int kSlipping = 35;
inline constexpr int kStatus = 36;
inline constexpr int kEnergy = 37;

inline constexpr int kTendonSize = 4;
inline constexpr int kLength = 0;
inline constexpr int kStretch = 1;
inline constexpr int kTension = 2;
inline constexpr int kTendonEnergy = 3;

inline constexpr int ContactOffset(int contact) { return kHeaderSize + contact * kContactSize; }
inline constexpr int TendonOffset(int ncontact, int tendon) {
  return kHeaderSize + ncontact * kContactSize + tendon * kTendonSize;
}
inline constexpr int Required(int ncontact, int ntendon) {
  return kHeaderSize + ncontact * kContactSize + ntendon * kTendonSize;
}

// Values of the kinematics status field.
inline constexpr int kStatusOk = 0;
inline constexpr int kStatusSingular = 1;
inline constexpr int kStatusIndefinite = 2;
inline constexpr int kStatusOutOfDomain = 3;
inline constexpr int kStatusSingularChart = 4;

}  // namespace layout
}  // namespace biomorph
