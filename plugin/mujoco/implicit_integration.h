// The MuJoCo side of the springs' linearly implicit step (plugin/physics/implicit_step.h, eqs. I.1
// and I.2).
//
// Every biomorph instance of a model whose `integration` is `implicit` (the default) keeps an
// ImplicitElement: the kinematic trees it acts on and, rewritten by each of its evaluations, its
// linearization there (contact: the 6 rows of the relative velocity of O to F at the application
// point, in C_f, with S K S and S D S; tendon: its row of ten_J with k_t and d_t while taut).
// The model's LAST biomorph instance (plugin ids follow <extension> order, and MuJoCo calls the
// passive plugins in id order) owns the ImplicitIntegrator in its plugin data; it reads the other
// instances' elements through d->plugin_data, so there is one system per mjData.
//  - At the owner's evaluation (the end of mj_passive, every instance evaluated) it latches the
//    step's start: v_n = qvel and M's blocks from MuJoCo's sparse d->M (the kinematic trees the
//    elements touch; M is block diagonal over trees). Every evaluation latches (one per step, plus
//    any mj_forward at the same state, which latches the same). A = M + h D_q + h^2 K_q is
//    assembled from the elements' linearizations and factored by Prepare, which reads no mjData
//    array: at advance, or earlier through PrepareImplicitStep (below), on any thread, between
//    mj_step1 and mj_step2. Under RK4 nothing is latched and the springs stay explicit: (I.1)
//    needs the explicit step's velocity change to be h M^-1 f_n, and RK4's is a combination of
//    stage evaluations along the step.
//  - Under backward_euler the constant takes each element's own deflection rate: a contact's
//    (ContactOutputs::deflection_rate: its frames moving with the bodies and along the surfaces at
//    Montana's rates), a tendon's L' = J v_n less its motor's move over the step, known at advance
//    (the controller writes d->ctrl between mj_step1 and mj_step2): -(q_end - q) / h.
//  - In mj_advance (MuJoCo calls the plugins' `advance` after it has updated qvel, qpos and time,
//    at the end of every integrator) under Euler, implicit and implicitfast the owner solves (I.1)
//    with v_exp = qvel, sets qvel = v and qpos += h (v - v_exp) (mj_integratePos). Dofs of trees
//    no element touches are left as MuJoCo stepped them.
// d->qacc stays MuJoCo's (explicit) acceleration of the step's start, d->qfrc_passive the
// springs' physical forces there. MuJoCo's own velocity derivatives (its dof damping under Euler,
// qDeriv under implicit/implicitfast) are not in A: the correction uses M where MuJoCo solved with
// M + h B or M - h qDeriv, exact when those vanish (the hands: free bones, no MuJoCo damping).
#pragma once

#include <memory>
#include <vector>

#include <mujoco/mujoco.h>

#include "plugin/mujoco/contact_model.h"
#include "plugin/mujoco/contact_state.h"
#include "plugin/physics/implicit_step.h"

namespace biomorph {

// implicit: the velocity form (I.2); backward_euler: (I.1); explicit: MuJoCo's integrator alone.
enum class Integration { kImplicit, kBackwardEuler, kExplicit };

// The model's integration: the `integration` key of its biomorph instances (`implicit`,
// `backward_euler` or `explicit`); instances that do not give it follow those that do, `implicit`
// when none does. Throws ConfigError naming `instance`, the key and its value when the value is
// none of these, or when it differs from an earlier instance's (one setting governs the model).
Integration ReadIntegration(const mjModel* m, int instance);

// The implicit data of one instance.
struct ImplicitElement {
  std::vector<int> trees;   // the distinct kinematic trees it acts on; J's columns are their dofs, in order
  std::vector<int> column;  // J's first column of each tree
  int columns = 0;
  int rows = 0;             // 0: no element (explicit integration, or nothing movable)
  ImplicitElementLinearization lin;
  std::vector<mjtNum> jac;            // 6 x nv scratch (mj_jac), for bodies that are not free roots
  std::vector<int> nonzero_column;    // tendon: J's column of each entry of its ten_J row
  // Contact: every body with dofs a free root alone in its tree (of 6 dofs), so that J has the
  // factored form ImplicitFreeContact (lin.free, set by LinearizeContact instead of lin.J);
  // free_access[t]: the model's access of tree t.
  bool free_form = false;
  int free_access[2] = {-1, -1};
  // backward_euler: the evaluation hands its deflection's own rate (lin.rate) for the constant.
  bool wants_rate = false;
  // A tendon's motor (null: none, or a contact) and its displacement q at the linearization: under
  // backward_euler, Advance adds the motor's move over the step, q at the step's end (d->ctrl then)
  // minus q here, to the stretch's rate L' - q' (the constant's -h k J^T (q_end - q)).
  const TendonConfig* motor = nullptr;
  double motor_displacement = 0.0;
};

ImplicitElement MakeContactElement(const mjModel* m, const ContactModel& model);
ImplicitElement MakeTendonElement(const mjModel* m, const TendonModel& model);
// The linearizations at d's present state (after the instance's evaluation). Allocation-free.
void LinearizeContact(const mjModel* m, const mjData* d, const ContactModel& model, const ContactOutputs& out,
                      bool separated, ImplicitElement* element);
void LinearizeTendon(const mjModel* m, const mjData* d, const TendonModel& model, const TendonOutputs& out,
                     ImplicitElement* element);

class ImplicitIntegrator {
 public:
  // elements: every biomorph instance's element, in plugin id order (those with rows == 0 skipped).
  ImplicitIntegrator(const mjModel* m, std::vector<const ImplicitElement*> elements, Integration form);

  // Latch records the step's start (v_n, M's blocks, the motors' displacements); Prepare
  // assembles and factors A from the elements' present linearizations when a latch is waiting for
  // it (else it does nothing); Advance prepares if need be, then solves and corrects d.
  void Latch(const mjModel* m, const mjData* d);
  void Prepare();
  void Advance(const mjModel* m, mjData* d);
  void Reset() { latched_ = pending_ = false; }
  // True from a latch until its A is assembled and factored (Prepare or Advance).
  bool pending() const { return pending_; }
  // The state of another mjData's integrator of the same model (mj_copyData).
  void CopyStateFrom(const ImplicitIntegrator& other);

  const ImplicitSystem& system() const { return system_; }
  // False when the last prepared A was not positive definite: that step keeps MuJoCo's velocity.
  bool factored() const { return factored_; }

 private:
  // A's assembly from `elements` (this integrator's, or a copied one's) and its factor.
  void Assemble(const std::vector<const ImplicitElement*>& elements);

  std::vector<const ImplicitElement*> elements_;
  std::vector<int> block_tree_;  // system block -> kinematic tree
  ImplicitSystem system_;
  std::vector<mjtNum> v_n_, dv_, qvel_delta_;
  // backward_euler: the elements with a motor (system element indices), their linearizations and
  // motor displacements as latched (so that a copy of the latched system finishes the step alike).
  std::vector<int> motor_elements_;
  std::vector<ImplicitElementLinearization> motor_lin_;
  std::vector<double> motor_latched_;
  bool backward_euler_ = false;  // (I.1), else (I.2)
  bool latched_ = false;
  bool pending_ = false;  // latched, A not yet assembled
  bool factored_ = false;
  double latch_time_ = 0.0;
  double h_ = 0.0;  // the latched step's timestep (s)
};

// The integrator for instance `owner` when it is the model's last biomorph instance and the
// model's integration is implicit or backward_euler (else null). owner_element: the owner's own element (its plugin
// data is not in d yet while it is being made); the others are read from d->plugin_data.
std::unique_ptr<ImplicitIntegrator> MakeImplicitIntegrator(const mjModel* m, const mjData* d, int owner,
                                                           const ImplicitElement* owner_element);

// The model's implicit system in d (its last biomorph instance's), null when the integration is
// explicit or the model has no biomorph instance.
const ImplicitIntegrator* FindImplicitIntegrator(const mjModel* m, const mjData* d);
ImplicitIntegrator* FindImplicitIntegrator(const mjModel* m, mjData* d);

// Assembles and factors the implicit system that d's last mj_step1 (or mj_forward) latched, which
// mj_step2 would otherwise do at its start of `advance`: bitwise the same step either way. It reads
// and writes only the owner's plugin data (no mjData array), so it may run on another thread
// between mj_step1 and mj_step2 beside anything that does not evaluate or step d (a controller's
// force distribution, say). Does nothing when nothing is latched or it is already prepared, under
// explicit integration and under RK4. No allocation, no exception.
void PrepareImplicitStep(const mjModel* m, mjData* d);

}  // namespace biomorph
