// Force distribution of a system of free bodies held by virtual-spring contacts and elastic
// tendons (thesis 2.6-2.7, eqs. 2.32-2.48), in generalized coordinates (nv = 6 n).
//
// Inputs, per control step (Eigen dynamic matrices, any layout Ref can view):
//   G     nv x s  contact map, G = J_c^T (J_c: the constrained contact-frame Jacobians, s rows)
//   T     nv x r  tendon map; from MuJoCo T = -ten_J^T (a tension t >= 0 shortens the tendon)
//   K     s x s   contact stiffness (block diagonal, symmetric positive definite)
//   Kt    r x r   tendon stiffness (diagonal, symmetric positive definite)
//   Gamma q x r   motor map, tau = Gamma t (eq. 2.30)
//
// Conventions settled here (checked by tests/distribution against an independently assembled
// spring network solved by energy minimisation):
//  - fbar = [f; t] (s + r) is defined by FB = Gbar fbar, Gbar = [G T] (eq. 2.32), FB the
//    generalized force the contacts and tendons apply to the bodies, the right-hand side of the
//    dynamics M theta'' + C theta' + N = FB (eq. 2.49).
//  - Elastic response (eq. 2.33), from passivity (the spring network stores the energy
//    1/2 d^T Kbar d, with d the spring deflections and fbar = -dU/dd):
//        delta fbar = Kbar Mx [dtheta; dq],   Mx = -[Gbar^T | Gamma_T^T],  Gamma_T = [0 Gamma],
//    i.e. Mx = [[-G^T, 0], [-T^T, -Gamma^T]] = [[-J_c, 0], [J_t, -Gamma^T]] with J_t = ten_J
//    stacked (= -T^T). The tendon row is [J_t, -Gamma^T] (t = kt (L - L0 - q) + t^:
//    q > 0 pays out). The contact row is -J_c when G = +J_c^T: the "J_c" of eq. 2.33's Mx is the
//    Jacobian of the deflection the force resists, which with FB = G f is -G^T (the thesis's own
//    G = Ad^T B of the force exerted by k on i is minus the Jacobian of k's displacement relative
//    to i, so its block reads +J_c). With +G^T the "response" would be anti-restoring.
//  - Particular solution (eq. 2.36 in the sign of FB = Gbar fbar):
//        fbar_p = Gbar_K^R FB,   Gbar_K^R = Kbar Gbar^T (Gbar Kbar Gbar^T)^-1,
//    so Gbar fbar_p = FB. It is the forces of the quasi-static response of the compliant system,
//    motors fixed, to an external load -FB (the thesis writes -Gbar_K^R because its FB there is
//    the external load). With a preload fbar^ (the forces at the reference equilibrium):
//        fbar_p = fbar^ + Gbar_K^R (FB - Gbar fbar^),
//    which is the thesis's fbar^ + ... when fbar^ is internal (Gbar fbar^ = 0) and always gives
//    Gbar fbar_p = FB.
//  - Active internal forces (eqs. 2.37-2.40): N = null(Gbar Kbar Mx) ((nv + q) x q) and E = a
//    basis of range(Kbar Mx N) (s + r x e), so Gbar E = 0, orthonormal in the metric of the
//    springs' complementary energy: E^T Kbar^-1 E = I (E = L Q with Q^T Q = I; the coefficients
//    of an internal force f are y = E^T Kbar^-1 f, InternalCoordinates). Since the leading nv x nv
//    block of Gbar Kbar Mx is -Gbar Kbar Gbar^T (invertible when Gbar has full row rank and Kbar
//    is positive definite), the null space has the explicit basis
//        N = [-(Gbar Kbar Gbar^T)^-1 Gbar Kbar Gamma_T^T; I_q]   (columns: unit motor moves),
//    and Kbar Mx N = -(I - Gbar_K^R Gbar) Kbar Gamma_T^T: the steady-state force change per unit
//    motor displacement. The tests compare E with an SVD null space of Gbar Kbar Mx.
//    e = rank(Kbar Mx N) <= min(q, s + r - nv); e = s + r - nv when every internal force is
//    controllable.
//  - Preload internal forces (eq. 2.47): Kbar' y, y in null(Gbar Kbar') ∩ null(Gamma_T Kbar'),
//    here Kbar' = Kbar (the forces are already in constrained components), so the subspace is
//    null([Gbar; Gamma_T]): internal forces that load no motor. Basis Ep (s + r x p),
//    Ep^T Kbar^-1 Ep = I.
//    E and Ep are Kbar^-1-orthogonal and together span null(Gbar): e + p = s + r - nv.
//  - Numerics: S = Gbar Kbar Gbar^T is never formed. With Kbar = L L^T (Cholesky of K and Kt),
//    D the diagonal that gives B = L^T Gbar^T D unit columns, and the column-pivoted QR
//    B = Q R P^T (Q = [Q1 Q2], Q1 m x nv): Gbar_K^R = L Q1 R^-T P^T D; the internal forces are
//    null(Gbar) = range(L Q2); Kbar Mx N = -L Q2 W with W = Q2^T L^T Gamma_T^T, so
//    E = L Q2 U1 and Ep = L Q2 U2, [U1 U2] the orthonormal Q of W's QR (range(W), null(W^T);
//    Gamma_T L Q2 z = W^T z): one small QR
//    of W splits the internal forces, e + p = s + r - nv by construction. Gbar E = 0 holds to
//    round-off times cond(B), not cond(B)^2. Q is never formed: the particular solution is one
//    triangular solve and nv reflectors on a vector, N and W come from Q^T applied to the m x q
//    motor columns, L Q2 from the reflectors applied to [0; U] (m x h).
//  - Fast path (options.method = kAuto, the default): the normal equations S = B^T B (the
//    weighted Gbar Kbar Gbar^T in the scaled coordinates), accumulated row by row over the
//    nonzeros of B (a contact or tendon row touches the few bodies it joins, so S costs ~nnz^2
//    per row, not m nv^2) and factored by a block-arrow Cholesky (controller/linalg/
//    block_arrow_cholesky.h): the coordinates that no row joins (the connected components of the
//    coordinate graph once options.hub_coordinates are removed: a hand's fingers, with the object
//    as the hub) are independent diagonal blocks, eliminated into the hub without fill. Then
//    Gbar_K^R FB = L B S^-1 D FB; with X = [0; Lt^T Gamma^T] and Z = S^-1 B^T X, N's top block is
//    -D Z and P = X - B Z = Q2 W (the same matrix the QR path reaches). The internal forces come
//    from P's columns (each relative to its motor's own square-root stiffness) in the order of a
//    column-pivoted QR of P, found without factoring P: P^T P = X^T X - (L_S^-1 B^T X)^T
//    (L_S^-1 B^T X) (S = L_S L_S^T) is q x q, and its diagonally pivoted Cholesky chooses the
//    columns a pivoted QR chooses (the largest remaining norm first). With P_sel the first h pivot
//    columns, E = L Q from their thin QR P_sel = Q R in pivot order, whose R is that pivoted
//    Cholesky's factor: Q = P_sel R^-1 (Cholesky QR, when every pivot is above 0.05; Gram-Schmidt
//    below that, where Cholesky QR would lose orthogonality as eps / pivot^2). Taken when the Cholesky pivots of S are
//    within 1e-5 of each other (cond(B) below ~1e5, so the squared condition number of S costs at
//    most ~1e-6 relative) and when every one of the h pivots of P keeps a norm above 1e-5 (so
//    p = 0, no preload forces, decided well above the Gram matrix's round-off); otherwise (rank
//    deficiency, ill conditioning, a preload subspace or a nearly dependent motor) the QR path
//    below runs, and it alone names an unresisted coordinate. kQR always takes the QR path.
//  - Banded basis (options.basis = kBanded): on the fast path, with diagonal stiffnesses and motors
//    that move every tendon independently (Lt^T Gamma^T of full row rank r, its normalised Gram
//    matrix's pivots above 1e-5), E = L U with U the banded basis of null(B^T) that
//    internal::BandedNullBasis (banded_null_basis.h) builds block by block: each block's (finger's)
//    internal forces from its tendons' projections, and grasp forces each balanced through the few
//    blocks before it. E spans null(Gbar) (e = h: its tendon rows have full column rank, so every
//    internal force is controllable and p = 0) but is not Kbar^-1-orthonormal; row i of E is zero
//    outside the columns internal_column_begin(i) .. internal_column_end(i) - 1, so an optimizer
//    over y costs each contact and tendon only its own columns, and the work grows linearly with
//    the blocks. Any internal force has the same coefficients' image E y in either basis (the
//    barrier optimizer is affine invariant, so it returns the same forces). When a premise of the
//    banded basis fails (banded_null_basis.h) the orthonormal basis is built instead
//    (banded_basis() false, every row's columns 0 .. e - 1).
//  - Rank decisions: column-pivoted QR with a relative tolerance (options.rank_tolerance) against
//    the scale 1 of normalised columns: rank(Gbar) = rank(B) (columns: the stiffness-weighted rows
//    of Gbar, normalised, so the units of the generalized coordinates do not matter; a motion is
//    "unresisted" when its stiffness is below tol^2 times its coordinates' own), e = rank(W) with
//    each column divided by |L^T Gamma_T^T e_j| (the motor's own square-root stiffness): a motor
//    whose tendon alone resists some motion (statically determinate) produces no internal force,
//    its column is round-off and adds nothing to e.
//
// Usage: construct once for the sizes (allocates), then per control step Update(...) and
// ParticularSolution(...), ActiveInternalBasis(), ... None of these allocate (checked by
// tests/distribution/no_allocation_test.cc). Problems come back as a DistributionStatus, never as
// NaN: after a failed Update the bases are empty and ParticularSolution returns kNotReady and
// writes zeros.
#pragma once

#include <vector>

#include <Eigen/Core>
#include <Eigen/Cholesky>

#include "controller/distribution/banded_null_basis.h"
#include "controller/distribution/distribution_status.h"
#include "controller/distribution/orthonormal_basis.h"
#include "controller/linalg/block_arrow_cholesky.h"

namespace biomorph {

enum class ForceDistributionMethod {
  kAuto,  // the normal equations when well conditioned and p = 0, else the QR path (see above)
  kQR,    // always the column-pivoted QR of B
};

// The basis E of the internal forces.
enum class ForceDistributionBasis {
  kOrthonormal,  // E^T Kbar^-1 E = I, every row of E dense
  kBanded,       // on the fast path, when it applies: a banded basis (see below); else kOrthonormal's
};

struct ForceDistributionOptions {
  ForceDistributionMethod method = ForceDistributionMethod::kAuto;
  ForceDistributionBasis basis = ForceDistributionBasis::kOrthonormal;
  double rank_tolerance = 1e-9;       // on column-normalised matrices (see above)
  double symmetry_tolerance = 1e-10;  // |K_ij - K_ji| <= tol * max |K| (likewise Kt)
  // Coordinates that may couple every block of the normal equations (a grasped object's six): the
  // fast path eliminates the blocks the other coordinates form into them (block-arrow Cholesky).
  // Empty: the connected components of the coordinates alone (one block when everything couples).
  std::vector<Eigen::Index> hub_coordinates;
};

class ForceDistribution {
 public:
  using Index = Eigen::Index;
  using MatrixRef = Eigen::Ref<const Eigen::MatrixXd>;
  using VectorRef = Eigen::Ref<const Eigen::VectorXd>;

  // nv generalized coordinates, s contact-force components, r tendons, q motors. Throws
  // std::invalid_argument for nv < 1, s < 0, r < 0, q < 0, s + r < 1, or invalid options (a hub
  // coordinate outside 0..nv-1 or given twice).
  ForceDistribution(Index nv, Index s, Index r, Index q,
                    const ForceDistributionOptions& options = {});

  // Recompute Gbar, Kbar, Gbar_K^R, Mx, N, E and Ep for the current configuration.
  DistributionStatus Update(const MatrixRef& G, const MatrixRef& T, const MatrixRef& K,
                            const MatrixRef& Kt, const MatrixRef& Gamma);
  // The same with the K, Kt and Gamma of the last Update, which must have accepted them (its
  // failure, if any, came from G or T); else kNotReady. Bitwise the results of Update with those
  // matrices, without comparing them (a controller's stiffnesses and motor map are constants).
  DistributionStatus UpdateGeometry(const MatrixRef& G, const MatrixRef& T);
  // True when the last Update accepted its K, Kt and Gamma (UpdateGeometry may follow).
  bool constants_accepted() const { return constants_accepted_; }

  // fbar_p = Gbar_K^R FB (eq. 2.36, sign of eq. 2.32), or with the preload fbar^.
  DistributionStatus ParticularSolution(const VectorRef& FB, Eigen::Ref<Eigen::VectorXd> fbar_p);
  DistributionStatus ParticularSolution(const VectorRef& FB, const VectorRef& fbar_hat,
                                        Eigen::Ref<Eigen::VectorXd> fbar_p);
  // fbar = fbar_p + E y (eq. 2.48); y has active_dimension() entries.
  // y = (E^T Kbar^-1 E)^-1 E^T Kbar^-1 f (E^T Kbar^-1 f for the orthonormal basis): the coefficients
  // of the Kbar^-1-orthogonal projection of f (m) onto range(E) (for f = E y', y = y'). Carries an
  // internal force over to the basis of a later Update. No allocation; zeros when not ready.
  void InternalCoordinates(const VectorRef& f, Eigen::Ref<Eigen::VectorXd> y) const;
  DistributionStatus Compose(const VectorRef& fbar_p, const VectorRef& y,
                             Eigen::Ref<Eigen::VectorXd> fbar) const;

  // The status of the last Update (kNotReady before the first).
  const DistributionStatus& status() const { return status_; }
  bool ready() const { return status_.ok(); }

  const ForceDistributionOptions& options() const { return options_; }
  Index nv() const { return nv_; }
  Index s() const { return s_; }
  Index r() const { return r_; }
  Index q() const { return q_; }
  Index m() const { return s_ + r_; }  // size of fbar

  // Valid after a successful Update.
  const Eigen::MatrixXd& Gbar() const;                                 // nv x m (formed on demand)
  const Eigen::MatrixXd& Kbar() const { return Kbar_; }                // m x m
  // Gbar_K^R, m x nv: formed on the first call after an Update (nv solves; ParticularSolution
  // never needs the matrix).
  const Eigen::MatrixXd& WeightedRightInverse() const;
  // Mx (m x (nv + q)) and N ((nv + q) x q): formed on the first call after an Update (the
  // controller needs neither).
  const Eigen::MatrixXd& MotionMatrix() const;
  const Eigen::MatrixXd& NullSpace() const;
  Index gbar_rank() const { return gbar_rank_; }
  Index active_dimension() const { return e_; }   // e
  Index preload_dimension() const { return p_; }  // p
  // True when the last successful Update took the normal-equations fast path.
  bool used_normal_equations() const { return normal_path_; }
  // E (m x e), Gbar E = 0 (eq. 2.40); E^T Kbar^-1 E = I unless banded_basis().
  ColumnBlock ActiveInternalBasis() const { return E_.leftCols(e_); }
  // True when the last successful Update built the banded basis (options.basis = kBanded).
  bool banded_basis() const { return banded_path_; }
  // Row i (0 <= i < m) of E is zero outside the columns internal_column_begin(i) ..
  // internal_column_end(i) - 1 (all e columns for the orthonormal basis).
  Index internal_column_begin(Index i) const { return banded_path_ ? banded_.column_begin(i) : 0; }
  Index internal_column_end(Index i) const { return banded_path_ ? banded_.column_end(i) : e_; }
  // E^T Kbar^-1 E (e x e, symmetric positive definite): the banded basis's Gram matrix in the
  // springs' metric, valid while banded_basis() (the orthonormal basis's is the identity).
  const Eigen::MatrixXd& InternalGram() const { return banded_.gram(); }
  // Ep (m x p), Gbar Ep = 0 and Gamma_T Ep = 0 (eq. 2.47), Ep^T Kbar^-1 Ep = I.
  ColumnBlock PreloadBasis() const { return Ep_.leftCols(p_); }

 private:
  DistributionStatus Fail(const DistributionStatus& status);
  // Update's work after the constants: Gbar, B, the fast path or the QR path.
  DistributionStatus FactorGeometry(const MatrixRef& G, const MatrixRef& T);
  // The checks both ParticularSolution overloads share (fbar_p's size, ready, FB's size); zeroes fbar_p.
  DistributionStatus CheckParticularInputs(const VectorRef& FB, Eigen::Ref<Eigen::VectorXd> fbar_p) const;
  // out = Gbar_K^R FB through the factorisation (no matrix formed, no allocation).
  void ApplyWeightedRightInverse(const VectorRef& FB, Eigen::Ref<Eigen::VectorXd> out) const;
  DistributionStatus CheckInput(const char* name, const MatrixRef& A, Index rows, Index cols) const;
  DistributionStatus CheckStiffness(const char* name, const MatrixRef& A,
                                    Eigen::LLT<Eigen::MatrixXd>& llt);
  // The fast path (see above); false (nothing committed) when it does not apply.
  bool TryNormalEquations(const MatrixRef& G, const MatrixRef& T);
  // The banded basis on the fast path's factor (E_, banded_path_); false when it does not apply.
  bool TryBandedBasis();
  // Ypt_ = (L_S^-1 B^T X)^T and the motors touching each block (motor_begin_, motor_end_), after
  // the fast path's factor.
  void ProjectMotors() const;
  // Gbar_ = [G T], and Bt_ = Gbar L, for this update when the first pass formed neither (diagonal
  // stiffnesses).
  void FormGbar(const MatrixRef& G, const MatrixRef& T);
  // Diagonal stiffnesses: the squared norms of Bt's rows into work_nv_ and Bt's nonzero count,
  // over every entry, or over the last pattern's entries when Bt still has it (else false).
  void DenseNormsAndCount(const MatrixRef& G, const MatrixRef& T);
  bool NormsOverPattern(const MatrixRef& G, const MatrixRef& T);
  void FormBt(const MatrixRef& G, const MatrixRef& T);
  // The block-arrow order of the coordinates from the nonzeros of B's rows (position_, block_ends_).
  void OrderCoordinates();
  // out = Lbar x (a row scaling when the stiffnesses are diagonal).
  void MultiplyByL(const Eigen::Ref<const Eigen::MatrixXd>& x, Eigen::Ref<Eigen::MatrixXd> out) const;
  // Q = orthonormal basis of range(A) (same shape; A of full column rank), no allocation.
  void Orthonormalise(const Eigen::Ref<const Eigen::MatrixXd>& A, Eigen::Ref<Eigen::MatrixXd> Q);

  Index nv_, s_, r_, q_;
  ForceDistributionOptions options_;
  DistributionStatus status_;

  // h = s + r - nv: the dimension of the internal forces.
  mutable Eigen::MatrixXd Gbar_;  // nv x m, formed when needed (gbar_formed_)
  mutable bool gbar_formed_ = false;
  Eigen::MatrixXd Kbar_;          // m x m
  Eigen::MatrixXd Lbar_;          // m x m, blockdiag of the Cholesky factors of K and Kt
  Eigen::MatrixXd B_;             // m x nv, Lbar^T Gbar^T D (unit columns)
  Eigen::VectorXd column_scale_;  // nv, D
  mutable Eigen::MatrixXd GR_;    // m x nv, formed on demand (gr_valid_)
  mutable bool gr_valid_ = false;
  Eigen::MatrixXd NQ_;            // nv x q, R^-1 Q1^T L^T Gamma_T^T
  Eigen::MatrixXd QZ_;            // m x h, Q [0; U]
  mutable Eigen::MatrixXd Mx_;    // m x (nv + q), formed on demand (mx_valid_)
  mutable Eigen::MatrixXd N_;     // (nv + q) x q, formed on demand on the fast path (n_valid_)
  mutable bool mx_valid_ = false, n_valid_ = false;
  Eigen::MatrixXd Gamma_;         // q x r, the last accepted motor map
  Eigen::MatrixXd LtGam_;         // r x q, Lt^T Gamma^T
  Eigen::MatrixXd XtX_;           // q x q, (Lt^T Gamma^T)^T Lt^T Gamma^T = X^T X
  Eigen::VectorXd motor_scale_;   // q, 1 / |X_j| (0 for a motor that moves no tendon)
  Eigen::MatrixXd QtGam_;         // m x q, Q^T [0; Lt^T Gamma^T]
  Eigen::MatrixXd W_;             // h x q, Q2^T Lbar^T Gamma_T^T, columns scaled per motor
  Eigen::MatrixXd F_;             // m x h, Lbar Q2 [U1 U2]
  Eigen::MatrixXd E_;             // m x min(h, q) (first e_ columns used)
  Eigen::MatrixXd Ep_;            // m x h (first p_ columns used)
  Eigen::VectorXd work_nv_;       // nv
  Eigen::VectorXd work_m_;        // m
  Eigen::VectorXd work_m2_;       // m
  mutable Eigen::VectorXd work_m3_, work_nv2_, work_nv3_, unit_nv_;  // m, nv, nv, nv (ApplyWeightedRightInverse)
  mutable Eigen::VectorXd work_coordinates_;  // m (InternalCoordinates)
  mutable double householder_scratch_ = 0.0;
  Eigen::LLT<Eigen::MatrixXd> llt_K_, llt_Kt_;
  OrthonormalBasis b_basis_;  // on B_ (m x nv): rank(Gbar), Householder reflectors of Q
  OrthonormalBasis w_basis_;  // on W_ (h x q): range(W) and its complement
  // Normal-equations path. "Permuted": rows in the block-arrow order (position_).
  Eigen::MatrixXd Bt_;            // nv x m, Gbar L: B^T before the column scaling D (the rows of B,
                                  // contiguous); with diagonal stiffnesses formed only when needed
  Eigen::MatrixXd Sp_;            // nv x nv, B^T B permuted (lower triangle of the arrow)
  BlockArrowCholesky arrow_;      // of Sp_
  std::vector<char> is_hub_;      // nv: options.hub_coordinates
  Eigen::VectorXi parent_;        // nv: union-find forest of the coordinates (OrderCoordinates)
  Eigen::VectorXi block_of_root_, block_start_;  // nv each
  Eigen::VectorXi position_;      // nv: coordinate k's row in the permuted order
  std::vector<Eigen::Index> block_ends_;  // nv capacity, block_count_ used
  Eigen::Index block_count_ = 0;
  Eigen::MatrixXi row_nz_;        // nv x m: column i lists row i's nonzero columns (row_nnz_(i))
  Eigen::VectorXi row_nnz_;       // m
  Eigen::MatrixXd row_values_;    // nv x m: column i, Gbar's values at row i's pattern entries
  Index b_nonzeros_ = 0;          // Bt's nonzeros in this update
  bool bt_formed_ = false;        // Bt_ holds this update's Gbar L (FormBt)
  bool pattern_valid_ = false;    // row_nz_, the ordering and the segments are B's last pattern's
  mutable Eigen::MatrixXd Ypt_;   // q x nv, permuted: (B^T X)^T, then (L_S^-1 B^T X)^T
  mutable std::vector<Eigen::Index> motor_begin_, motor_end_;  // nv capacity, block_count_ used: the motors touching each block
  mutable bool motors_projected_ = false;  // Ypt_ is this update's (ProjectMotors)
  mutable Eigen::MatrixXd Zp_;    // nv x q, permuted: S^-1 B^T X (the chosen columns first; N on demand)
  Eigen::MatrixXd gram_;          // q x q, P^T P (columns of P relative to their motors)
  Eigen::MatrixXd gram_factor_;   // h x q, pivoted Cholesky rows of gram_ (columns: P's columns)
  Eigen::VectorXd gram_diagonal_; // q, the remaining diagonal
  Eigen::VectorXi chosen_;        // q, P's columns in pivot order (the first h chosen)
  Eigen::MatrixXd Zt_;            // h x nv, permuted: Z^T of the chosen columns
  Eigen::MatrixXd Pt_;            // h x m, (X - B Z)^T of the chosen columns
  Eigen::MatrixXd P_;             // m x h, X - B Z of the chosen columns (relative to their motors), then Q
  Eigen::MatrixXd gram_r_;        // h x h, R of the chosen columns: R^T R = their Gram matrix
  Eigen::MatrixXd Btp_;           // nv x m, B^T permuted (valid on each row's two segments)
  // Row i of B, permuted, is zero outside its block segment [segment_begin_, segment_end_) and its
  // hub segment [hub_segment_begin_, hub_segment_end_) (a row touches one block at most).
  Eigen::VectorXi segment_begin_, segment_end_, hub_segment_begin_, hub_segment_end_;  // m each
  Eigen::VectorXi block_of_position_;  // nv: the block of each permuted row, -1 for the hub
  // B's rows in runs of consecutive rows with the same two segments (a contact's components): run g
  // is rows row_group_begin_[g] .. row_group_begin_[g + 1] - 1.
  std::vector<Eigen::Index> row_group_begin_;  // m + 1 capacity, row_group_count_ + 1 used
  Eigen::Index row_group_count_ = 0;
  bool normal_path_ = false;
  // Banded basis (options.basis = kBanded).
  internal::BandedNullBasis banded_;
  bool banded_path_ = false;          // the last successful Update built it
  bool motors_cover_tendons_ = false; // Lt^T Gamma^T has full row rank r (a premise of the banded basis)
  Eigen::MatrixXd tendon_gram_;       // r x r: Lt^T Gamma^T Gamma Lt, normalised, then its Cholesky factor
  Index gbar_rank_ = 0, e_ = 0, p_ = 0;
  bool stiffness_factored_ = false;  // Kbar_, Lbar_ hold a checked, factored K and Kt
  bool stiffness_diagonal_ = false;  // ... and both are diagonal
  bool motors_factored_ = false;     // Gamma_, LtGam_, XtX_ hold the last accepted Gamma (and Kt)
  bool constants_accepted_ = false;  // the last Update accepted K, Kt and Gamma (UpdateGeometry)
};

}  // namespace biomorph
