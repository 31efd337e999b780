// A banded basis of the internal forces null(B^T) for the force distribution's fast path, built
// block by block of the block-arrow normal equations (a hand: one block per finger, the grasped
// object's coordinates as the hub), in the scaled force coordinates u = Lbar^-1 fbar of
// force_distribution.h (B = Lbar^T Gbar^T D, so Gbar fbar = 0 <=> B^T u = 0).
//
// The rows of B split into groups: the rows that touch block b (group b), and the rows that touch
// the hub alone (the last group). With B_b the rows of group b on block b's coordinates and X_b
// the unit vectors of its tendon rows:
//  - N_b = (I - B_b S_b^-1 B_b^T) X_b (S_b = B_b^T B_b, the arrow's diagonal block, already
//    factored) spans null(B_b^T) when the group has as many tendons as rows beyond its
//    coordinates: each tendon's tension with the contact forces it balances in the block;
//    N_b^T N_b is its Gram matrix, and the tendon rows of N_b are that same matrix, so these
//    forces are all seen by the tendons. The hub-only group (tendons alone) has N = I.
//  - C_b = H_b N_b (H_b: the group's rows on the hub) splits N_b by an orthogonal V_b =
//    [V_r V_n]: the local internal forces N_b V_n (C_b V_n = 0: they load no hub coordinate) and
//    the drives N_b V_r, whose hub loads D_b = C_b V_r have full column rank.
//  - Grasp forces: a group's drives whose hub load lies in the span of the earlier groups' hub
//    loads, balanced through the least-norm combination of the drives of the nearest earlier
//    groups (the window: just enough of them to span it, one more while that span is
//    ill-conditioned). So each grasp force involves a few consecutive groups (on a hand a finger
//    and the two before it), never all of them.
// Columns in group order, each group's grasp forces then its local ones, so every row of U is
// nonzero only in one contiguous range of columns (column_begin(i) .. column_end(i) - 1): the
// group's own columns and the grasp forces of the later groups that balance through it.
//
// U is a basis (full column rank, B^T U = 0 to round-off) but not orthonormal; its Gram matrix
// U^T U is factored for the coordinates of a given force (Coordinates). Compute returns false
// (nothing usable) when a premise fails: a group with another number of tendons than rows beyond
// its coordinates, a contact row on the hub alone, a tendon direction (nearly) absorbed by its
// block (a pivot of N_b's Gram matrix below 1e-5 of its unit length), a rank decision within
// (1e-12, 1e-8] of a matrix's scale, a window whose loads span the hub with a Gram pivot ratio
// below 1e-7 even with every earlier group, or a Gram matrix of U with a pivot ratio below 1e-6;
// the caller then builds an orthonormal basis.
//
// Sized once (allocates); Compute and Coordinates never allocate.
#pragma once

#include <vector>

#include <Eigen/Core>
#include <Eigen/Cholesky>

#include "controller/linalg/block_arrow_cholesky.h"

namespace biomorph::internal {

// The rows of B as the force distribution's fast path holds them: coordinates permuted into the
// block-arrow order (blocks, then the hub), row i in column i of rows (nv x m), valid only on its
// block segment [segment_begin[i], segment_end[i]) and its hub segment [hub_begin[i], hub_end[i]).
struct PermutedRows {
  const Eigen::MatrixXd* rows = nullptr;  // nv x m
  const int* segment_begin = nullptr;      // m each
  const int* segment_end = nullptr;
  const int* hub_begin = nullptr;
  const int* hub_end = nullptr;
  const int* block_of_position = nullptr;  // nv: a permuted coordinate's block, -1 in the hub
  Eigen::Index first_tendon = 0;           // rows first_tendon.. are tendons (s)
};

class BandedNullBasis {
 public:
  using Index = Eigen::Index;
  using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

  BandedNullBasis(Index m = 0, Index nv = 0);

  // Builds U for B's rows and the factored normal equations (its diagonal blocks chol(S_b)).
  bool Compute(const PermutedRows& rows, const BlockArrowCholesky& arrow, const Index* block_ends,
               Index block_count);

  Index dimension() const { return h_; }  // the columns of U: m - nv
  // m x h: the basis in the scaled force coordinates (the first dimension() columns).
  const RowMatrix& U() const { return U_; }
  int column_begin(Index i) const { return column_begin_(i); }
  int column_end(Index i) const { return column_end_(i); }
  // U^T U (h x h, symmetric), the Gram matrix Coordinates solves with.
  const Eigen::MatrixXd& gram() const { return gram_; }
  // y = (U^T U)^-1 U^T v (h entries): the coefficients of v's orthogonal projection onto range(U).
  void Coordinates(const Eigen::Ref<const Eigen::VectorXd>& v, Eigen::Ref<Eigen::VectorXd> y) const;

 private:
  // One group of rows and its pieces (offsets into the shared stores).
  struct Group {
    Index row_begin = 0, row_count = 0;  // rows_of_group_[row_begin ..)
    Index tendons = 0;                   // nt: columns of N
    Index drives = 0;                    // r: columns of V_r (rank of C)
    Index n_offset = 0;                  // N (row_count x nt) in n_store_
    Index v_offset = 0;                  // V (nt x nt) in v_store_
    Index d_offset = 0;                  // D (nh x r) as columns d_offset.. of D_
    Index grasp_begin = 0, grasp_count = 0, local_begin = 0;  // U's columns
    Index window_first = 0;              // the first group balancing this one's grasp forces
  };
  bool BuildGroups(const PermutedRows& rows, Index block_count);
  bool BlockNullSpace(const PermutedRows& rows, const BlockArrowCholesky& arrow, Index begin, Index end,
                      Group& group);
  bool GraspForces();
  Eigen::Map<RowMatrix> N(const Group& g) {
    return Eigen::Map<RowMatrix>(n_store_.data() + g.n_offset, g.row_count, g.tendons);
  }
  Eigen::Map<Eigen::MatrixXd> V(const Group& g) {
    return Eigen::Map<Eigen::MatrixXd>(v_store_.data() + g.v_offset, g.tendons, g.tendons);
  }
  // W = N V (row_count x nt): the drives (first r columns), then the local forces.
  Eigen::Map<Eigen::MatrixXd> W(const Group& g) {
    return Eigen::Map<Eigen::MatrixXd>(w_store_.data() + g.n_offset, g.row_count, g.tendons);
  }
  // Adds the drives' combinations W_r A to U's columns column .. column + A.cols() - 1 over the
  // group's rows (A: r x count).
  void AddDrives(const Group& g, const Eigen::Ref<const Eigen::MatrixXd>& A, Index column);

  Index m_ = 0, nv_ = 0, nh_ = 0, h_ = 0;
  std::vector<Group> groups_;       // capacity nv + 1
  Eigen::VectorXi group_of_row_;    // m
  Eigen::VectorXi rows_of_group_;   // m: rows sorted by group
  Eigen::VectorXi tendon_row_;      // m: each group's tendon rows (their places among its rows)
  Eigen::VectorXd n_store_, v_store_, w_store_;
  Eigen::MatrixXd D_;               // nh x m: every group's hub loads
  Eigen::MatrixXd Y_;               // m x nv: (S_b^-1 B_b^T X_b)^T, a right-hand side per row
  Eigen::MatrixXd C_;               // nv x m: one group's C (nh x nt)
  Eigen::MatrixXd Qc_, Qw_;         // nh x nh: orthonormal spans of the hub loads (all, window)
  Eigen::MatrixXd M_, Mq_, Gm_;     // nh x m, nh x m, nh x nh: the window's loads
  Eigen::MatrixXd A_;               // m x m: a group's new grasp combinations (r x new)
  Eigen::MatrixXd X_;               // m x m: their balances in the window (its drives x new)
  RowMatrix product_;               // m x m: a group's rows of new columns
  Eigen::MatrixXd split_;           // m x m: scratch of the row-space split
  RowMatrix U_;                     // m x h, row-major: each row's columns contiguous
  Eigen::VectorXi column_begin_, column_end_;  // m
  Eigen::MatrixXd gram_;            // h x h
  Eigen::LLT<Eigen::MatrixXd> gram_llt_;
};

}  // namespace biomorph::internal
