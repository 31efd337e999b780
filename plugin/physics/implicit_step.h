// The linearly implicit step of the plugins' springs and dampers, as a velocity correction of the
// step an integrator has already taken with the springs' forces explicit.
//
// Springs and dampers ("elements": the contacts' virtual springs, the tendons) act on the dofs of a
// few blocks (MuJoCo's kinematic trees: one free bone is one block of 6 dofs). Element e, linearized
// at the step's start, maps the velocity v to the rate of its r_e constrained deflections, J_e v,
// and resists them with the diagonal stiffness K_e and damping D_e (N/m or N m/rad, N s/m or
// N m s/rad, per row). With M the mass matrix at the step's start (block diagonal over the blocks),
// v_n the velocity there, v_exp the velocity the explicit step produced (every force included, the
// springs' too, at the step's start: M (v_exp - v_n) = h f_n), K_q = sum_e J_e^T K_e J_e and
// D_q = sum_e J_e^T D_e J_e, two forms:
//
//   velocity form    (M + h D_q + h^2 K_q) (v - v_n) = M (v_exp - v_n)                         (I.2)
//   backward Euler   (M + h D_q + h^2 K_q) (v - v_n) = M (v_exp - v_n) - h^2 sum_e J_e^T K_e r_e (I.1)
//
// (I.1) is backward Euler linearized at the step's start, M (v - v_n) = h (f_n - sum_e J_e^T K_e
// (h r_e + h J_e (v - v_n)) - D_q (v - v_n)): each deflection at the step's end taken as its value
// at the start plus h times its own rate r_e there and h J_e times the velocity change. r_e is
// J_e v_n unless the element gives it (ImplicitElementLinearization::rate: J_e v_n leaves out the
// motion of its anchors and of its motor); (I.2) lets the stiffness act on the velocity change
// only. Both keep an equilibrium (v_n = 0, f_n = 0) exactly and are stable at any h for the linear
// part. For one mode x'' + c x' + omega^2 x = 0 after the
// semi-implicit explicit step (a = (omega h)^2):
//  - (I.1): backward Euler: the undamped energy falls by exactly 1 / (1 + a) per step (L-stable:
//    modes with omega h >> 1 vanish within a step); a motor-driven equilibrium moving at speed u is
//    followed h u behind unless r_e takes the motor's move over the step (the caller's
//    AddElementConstant: mujoco/implicit_integration.h);
//  - (I.2): semi-implicit Euler with omega'^2 = omega^2 / (1 + c h + a), c' = c / (1 + c h + a):
//    (omega' h)^2 + 2 c' h < 2, stable at any h; undamped it conserves
//    v^2 + omega'^2 x^2 - h omega'^2 x v (no numerical dissipation; stiff modes are slowed to
//    omega' < 1 / h and damped only by their own damping), and it follows a moving equilibrium
//    without that lag.
//
// A = M + h D_q + h^2 K_q is block sparse: blocks couple only through elements. It is factored as
// L L^T by blocks (right-looking block Cholesky) in an elimination order chosen at construction by
// minimum fill (ties: minimum degree) on the block graph, with the fill that order makes computed then: every block of L,
// every update of the factorization, every element's target blocks are found once, the per-step
// work touches preallocated storage only (no allocation, no search). For a hand the blocks are the
// bones and the object; a finger's bones couple only among themselves (joints, tendons) and its tip
// with the object, so the bones go first and the object last, and L has the pattern of A (the
// "arrow": no fill across fingers); the cost is linear in the number of fingers and of hands.
#pragma once

#include <cstddef>
#include <vector>

namespace biomorph {

// Which blocks an element touches, in the order of its Jacobian's column groups.
struct ImplicitElementPattern {
  int rows = 0;             // r_e <= 6
  std::vector<int> blocks;  // distinct block indices; the Jacobian's columns are their dofs, in this order
};

// A free body's columns of a contact's Jacobian (a free joint: its 6 dofs are the joint anchor's
// linear velocity, world axes, then the angular velocity, body axes).
struct ImplicitFreeBody {
  double sign = 1.0;  // s: +1 or -1
  double R[9] = {};   // world from body, row-major
  double r[3] = {};   // the contact point minus the joint's anchor, world
};

// The factored form of a 6-row contact element whose blocks are all free bodies (one or two
// blocks of 6 dofs, body[x] for the pattern's block x). Its rows are in the contact frame C
// (R_C: world from C), 3 linear then 3 angular; with [r]_x the cross-product matrix, block x of J is
//   J_x = s_x [[R_C^T, -R_C^T [r_x]_x R_x], [0, R_C^T R_x]].
// When it is set (and the element's blocks are such free bodies), ImplicitSystem::AddElement
// assembles A's blocks and the backward-Euler constant from this form and does not read J.
struct ImplicitFreeContact {
  bool set = false;
  double R_C[9] = {};  // row-major
  ImplicitFreeBody body[2];
};

// An element's linearization at the step's start.
struct ImplicitElementLinearization {
  bool active = false;        // false: the element adds nothing this step (a slack tendon, an open contact)
  double stiffness[6] = {};   // K_e per row (>= 0)
  double damping[6] = {};     // D_e per row (>= 0)
  std::vector<double> J;      // r_e x (sum of the blocks' sizes), row-major
  ImplicitFreeContact free;   // optional: J's factored form (a contact between free bodies), read instead of J
  // Optional: the deflections' own rate at the step's start per row (in the rows' coordinates, those
  // K_e acts on), which backward Euler's constant h^2 J^T K_e rate then takes instead of
  // h^2 J^T K_e J v_n (J v_n leaves out the motion of the springs' anchors and motors).
  bool rate_set = false;
  double rate[6] = {};
};

class ImplicitSystem {
 public:
  ImplicitSystem() = default;
  // block_sizes: the dofs of each block; the system's vector is the blocks' dofs concatenated in
  // block order. Throws std::invalid_argument on an element of more than 6 rows or a bad block index.
  ImplicitSystem(std::vector<int> block_sizes, std::vector<ImplicitElementPattern> elements);

  int blocks() const { return static_cast<int>(block_size_.size()); }
  int dofs() const { return dofs_; }
  int block_size(int b) const { return block_size_[b]; }
  int block_offset(int b) const { return block_offset_[b]; }
  const std::vector<int>& elimination_order() const { return order_; }
  // The number of off-diagonal blocks of L (the pattern of A plus the fill).
  int factor_blocks() const { return static_cast<int>(off_slot_count_); }
  int fill_blocks() const { return fill_blocks_; }
  // A linearization sized for element e (its J allocated, zeros).
  ImplicitElementLinearization MakeLinearization(int e) const;

  // --- per step (allocation-free) ---
  // Starts a new A: M's blocks are set from mass(b) (row-major block_size(b)^2, symmetric, written
  // by the caller through MassBlock after Begin), elements are added with AddElement.
  void Begin();
  double* MassBlock(int b) { return mass_.data() + mass_offset_[b]; }
  // Adds element e's h D_e + h^2 K_e to A and, for backward Euler (v_n: the system vector at the
  // step's start; null for the velocity form), h^2 J^T K J v_n to the right-hand side's constant
  // (h^2 J^T K rate when lin.rate_set).
  void AddElement(int e, const ImplicitElementLinearization& lin, double h, const double* v_n);
  // Adds h^2 J^T K_e rate (rate: element e's r_e rows) to the constant (backward Euler), after
  // AddElement and before Solve; the factorization is unchanged. An inactive element adds nothing.
  void AddElementConstant(int e, const ImplicitElementLinearization& lin, double h, const double* rate);
  // Factors A = M + h D_q + h^2 K_q. False when A is not positive definite (or not finite): Solve
  // must then not be used.
  bool Factor();
  // Given dv_exp = v_exp - v_n (system vector), writes dv = v - v_n of (I.1) / (I.2) into dv (may
  // alias).
  void Solve(const double* dv_exp, double* dv);
  // The number of dofs M (its mass blocks) times x, for the caller's checks: y = M x.
  void MultiplyMass(const double* x, double* y) const;
  // For checks, after the elements are added and before Factor: A = M + h D_q + h^2 K_q as a dense
  // row-major dofs x dofs matrix into A, and the constant h^2 K_q v_n (system vector).
  void DenseMatrix(double* A) const;
  const double* constant() const { return constant_.data(); }

 private:
  struct Update {  // A_ij -= L_ik L_jk^T at the elimination of k (i, j in the column of k)
    int target, left, right, rows, cols, inner;
  };
  std::vector<int> block_size_, block_offset_, mass_offset_;
  int dofs_ = 0;
  std::vector<ImplicitElementPattern> elements_;
  std::vector<int> order_;     // elimination order (block indices)
  std::vector<int> position_;  // block -> position in the order
  // L's storage: the diagonal block of each block (slot = block index), then the off-diagonal
  // blocks; slot_offset_ into values_. The slot of the off-diagonal block (j, k) (j later in the
  // order) holds its transpose, row-major: A_kj = A_jk^T while A is assembled, then L_jk^T, so that
  // the factorization's and the solve's inner loops run along contiguous rows.
  std::vector<int> slot_offset_;
  size_t off_slot_count_ = 0;
  int fill_blocks_ = 0;
  // Column k (by position): its off-diagonal slots and their row blocks, in column_begin_ ranges.
  std::vector<int> column_begin_, column_slot_, column_row_;
  std::vector<int> update_begin_;
  std::vector<Update> updates_;
  // Element e's targets: for each pair (a, b) of its blocks, the slot and whether it holds
  // (a, b) or its transpose; element_begin_ ranges.
  struct Target {
    int slot, a, b;  // a, b: the element's block positions (0-based within its list)
    bool transpose;  // the slot holds block (b, a)
    // The slot's block (first, second) = (a, b), or (b, a) when transposed: their sizes, their
    // first columns in the element's Jacobian, and the slot's offset into values_.
    int rows, cols, first_column, second_column, offset;
  };
  std::vector<int> element_begin_, element_column_, element_group_begin_, element_columns_;
  // element e's 6-row contact can take the factored form (every block of 6 dofs, at most two).
  std::vector<char> element_free_;
  void AddFreeContact(int e, const ImplicitElementLinearization& lin, double h, const double* v_n);
  void AddRankOneTarget(const ImplicitElementLinearization& lin, const Target& target, int base, int columns,
                        const double* w, const int* active, int count, int sa, int sb);
  void AddRowElement(int e, const ImplicitElementLinearization& lin, double w);
  std::vector<Target> targets_;
  std::vector<double> values_, mass_, constant_, scratch_;
  std::vector<double> inverse_diagonal_;  // 1 / L's diagonal, per dof (Factor)
};

}  // namespace biomorph
