#!/usr/bin/env python3
"""Mutation testing of biomorph: plants one bug at a time and checks that a test notices.

    nice -n 10 scripts/mutate.py                    # every mutant, on a copy of HEAD
    nice -n 10 scripts/mutate.py --rev 08a3ada      # the suite of another commit
    scripts/mutate.py --list                        # the mutants
    nice -n 10 scripts/mutate.py --only C1 C2       # some of them

Each mutant is a textual edit of one source file (the original text must occur exactly once). The
script copies the tree of --rev (git archive) to a scratch folder (--scratch, default
/tmp/biomorph_mutate/<rev>), configures and builds it once there (no benchmarks, no Python
package, no unity build, so that a mutant recompiles one file), checks that the selected tests
pass unmutated, then for each mutant alone: edits the file, rebuilds the test executables it
names (incrementally), runs their tests with ctest (-R from the executables' own test lists),
tier by tier and stopping at the first failure, and restores the file. A mutant is killed when a
test fails or times out; it survives when every selected test passes. A mutant that does not
compile is reported as stillborn, one whose text is not in the tree (the code moved) as
inapplicable; both are left out of the score.

Not part of CI: a run takes 40 to 60 minutes on two shared cores, about 20 of them the first
build (README.md, Tests, gives the scores and times).
Python 3 standard library only.
"""
import argparse
import hashlib
import json
import os
import re
import shutil
import subprocess
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

# Test executables (CMake targets) grouped as the mutants use them. Tiers run in order; the cheap
# unit tests come first.
SURFACES = ["surfaces_test"]
KINEMATICS = ["kinematics_montana_test", "kinematics_rolling_invariant_test", "kinematics_relative_twist_test",
              "kinematics_montana_memo_test"]
PLUGIN_UNIT = ["plugin_physics_test", "plugin_state_test", "plugin_config_test", "plugin_registration_test",
               "plugin_allocation_test", "plugin_implicit_stability_test", "models_hand3_test",
               "models_hand3_plugin_test"]
PLUGIN_SCENARIO = ["plugin_scenario_test", "models_hand3_passive_test", "plugin_plain_mujoco_test",
                   "plugin_rolling_order_test", "plugin_atlas_test", "plugin_turntable_test"]
CONTROL_UNIT = ["control_unit_test", "control_no_allocation_test", "dynamics_mujoco_test"]
CONTROL_SCENARIO = ["control_hand_manipulation_test"]
DISTRIBUTION = ["distribution_test", "distribution_no_allocation_test"]
OPTIMIZER = ["optimizer_test", "optimizer_no_alloc_test"]
TRAJECTORY = ["trajectory_test", "trajectory_settings_test"]
CLI = ["cli_test", "cli_options_test", "cli_verdict_test"]

CORE_TIERS = [PLUGIN_UNIT, PLUGIN_SCENARIO + CONTROL_UNIT, CONTROL_SCENARIO]
PLUGIN_TIERS = [PLUGIN_UNIT, PLUGIN_SCENARIO + CONTROL_UNIT, CONTROL_SCENARIO]
CONTROLLER_TIERS = [CONTROL_UNIT, CONTROL_SCENARIO + CLI]


def mutant(ident, area, path, old, new, tiers, what):
    return {"id": ident, "area": area, "path": path, "old": old, "new": new, "tiers": tiers, "what": what}


MUTANTS = [
    # Surfaces (plugin/surfaces).
    mutant("S1", "surfaces", "plugin/surfaces/sphere.cc",
           "d.c_uv = R * Vec3(sv * su, -sv * cu, 0.0);", "d.c_uv = R * Vec3(-sv * su, sv * cu, 0.0);",
           [SURFACES] + CORE_TIERS, "sphere chart: sign of c_uv"),
    mutant("S2", "surfaces", "plugin/surfaces/saddle.cc",
           "const double r1 = 2.0 * a_ * v;  // r'", "const double r1 = a_ * v;  // r'",
           [SURFACES] + CORE_TIERS, "saddle profile slope r' without its factor 2"),
    mutant("S3", "surfaces", "plugin/surfaces/surface.cc",
           "const double k_uv = -d.c_uv.dot(n) / (norm_u * norm_v);",
           "const double k_uv = d.c_uv.dot(n) / (norm_u * norm_v);",
           [SURFACES] + CORE_TIERS, "curvature form: sign of the off-diagonal term"),
    mutant("S4", "surfaces", "plugin/surfaces/surface.cc",
           "g.torsion << y.dot(d.c_uu) / (norm_u * norm_u),",
           "g.torsion << y.dot(d.c_uu) / (norm_u * norm_v),",
           [SURFACES] + CORE_TIERS, "torsion form: |c_u| |c_v| for |c_u|^2"),
    mutant("S5", "surfaces", "plugin/surfaces/geometry_memo.h",
           "std::memcmp(alpha, other.alpha, sizeof(alpha)) == 0;",
           "std::memcmp(alpha, other.alpha, sizeof(double)) == 0;",
           [SURFACES] + CORE_TIERS, "geometry memo keyed on u alone"),
    # Contact kinematics (plugin/kinematics).
    mutant("K1", "kinematics", "plugin/kinematics/contact_kinematics.cc",
           "twist.tail<3>() = R_Lf_W * (w_F_W - w_O_W);", "twist.tail<3>() = R_Lf_W * (w_O_W - w_F_W);",
           [KINEMATICS] + CORE_TIERS, "relative angular velocity reversed"),
    mutant("K2", "kinematics", "plugin/kinematics/contact_kinematics.cc",
           "R << c, -s, -s, -c;", "R << c, s, s, -c;",
           [KINEMATICS] + CORE_TIERS, "R_psi (eq. 1.44) with the sign of sin flipped"),
    mutant("K3", "kinematics", "plugin/kinematics/contact_kinematics.cc",
           "    speed_o = map.R_psi * speed_f;\n", "    speed_o = speed_f;\n",
           [KINEMATICS] + CORE_TIERS, "rolling rate of o without R_psi (eq. 1.46)"),
    mutant("K4", "kinematics", "plugin/kinematics/contact_kinematics.cc",
           "+ map.torsion_o.dot(speed_o);", "- map.torsion_o.dot(speed_o);",
           [KINEMATICS] + CORE_TIERS, "psi rate: sign of o's torsion term"),
    mutant("K5", "kinematics", "plugin/kinematics/contact_kinematics.cc",
           "advanced->alpha_f = eta.alpha_f + k2.alpha_f_dot;", "advanced->alpha_f = eta.alpha_f + k1.alpha_f_dot;",
           [KINEMATICS] + CORE_TIERS, "the screw advance of alpha_f first order (k1 for the midpoint's k2)"),
    mutant("K6", "kinematics", "plugin/kinematics/montana_memo.h",
           "alpha_o(0), alpha_o(1), psi,", "alpha_o(0), alpha_o(1), 0.0,",
           [KINEMATICS] + CORE_TIERS, "the Montana memo keyed without psi"),
    # Virtual springs (plugin/physics).
    mutant("P1", "springs", "plugin/physics/virtual_spring.cc",
           "Vec6 force = elastic - mask.cwiseProduct(damping.cwiseProduct(relative_velocity_Cf));",
           "Vec6 force = elastic + mask.cwiseProduct(damping.cwiseProduct(relative_velocity_Cf));",
           CORE_TIERS, "damping sign"),
    mutant("P2", "springs", "plugin/physics/virtual_spring.cc",
           "mask.cwiseProduct(-stiffness.cwiseProduct(r.deflection)) + preload;",
           "mask.cwiseProduct(-stiffness.cwiseProduct(r.deflection)) - preload;",
           CORE_TIERS, "preload sign"),
    mutant("P3", "springs", "plugin/physics/virtual_spring.cc",
           "mask(3 + (parameters.hinge_axis == 0 ? 1 : 0)) = 1.0;",
           "mask(3 + (parameters.hinge_axis == 0 ? 0 : 1)) = 1.0;",
           CORE_TIERS, "hinge blocks its rolling axis instead of the other tangent rotation"),
    mutant("P4", "springs", "plugin/physics/virtual_spring.cc",
           "if (norm > bound) {", "if (norm > 2.0 * bound) {",
           CORE_TIERS, "slip only beyond twice the friction cone"),
    # Tendons (plugin/physics, plugin/mujoco/tendon_plugin.cc).
    mutant("T1", "tendons", "plugin/physics/elastic_tendon.cc",
           "r.tension = std::max(0.0, p.stiffness * r.stretch + p.damping * length_rate + p.preload);",
           "r.tension = p.stiffness * r.stretch + p.damping * length_rate + p.preload;",
           CORE_TIERS, "tendon pushes (tension-only clamp removed)"),
    mutant("T2", "tendons", "plugin/physics/elastic_tendon.cc",
           "p.damping * length_rate + p.preload);", "p.damping * length_rate - p.preload);",
           CORE_TIERS, "tendon preload sign"),
    mutant("T3", "tendons", "plugin/mujoco/tendon_plugin.cc",
           "for (int k = 0; k < m->ten_J_rownnz[tendon]; ++k)", "for (int k = 0; k < m->ten_J_rownnz[tendon] - 1; ++k)",
           PLUGIN_TIERS, "off-by-one in the tendon Jacobian row walk"),
    mutant("T4", "tendons", "plugin/mujoco/tendon_plugin.cc",
           "if (!(m->opt.disableflags & mjDSBL_CLAMPCTRL) && m->actuator_ctrllimited[motor]) {",
           "if (false) {",
           PLUGIN_TIERS, "the plugin ignores the motor's ctrlrange"),
    # Plugin adapter (plugin/mujoco).
    mutant("A1", "plugin adapter", "plugin/mujoco/contact_plugin.cc",
           "const Vec3 torque = M + (p - ToVec3(d->xanchor + 3 * a.free_joint)).cross(F);",
           "const Vec3 torque = M + F.cross(p - ToVec3(d->xanchor + 3 * a.free_joint));",
           PLUGIN_TIERS, "free body: lever-arm torque with the wrong sign"),
    mutant("A2", "plugin adapter", "plugin/mujoco/contact_plugin.cc",
           "ApplyWrench(m, d, ci.access[0], -r.force_O_W, -r.moment_O_W, point);",
           "ApplyWrench(m, d, ci.access[0], -r.force_O_W, r.moment_O_W, point);",
           PLUGIN_TIERS, "the reaction moment on F not reversed"),
    mutant("A3", "plugin adapter", "plugin/mujoco/contact_plugin.cc",
           "RemoveRollingWork(charted, X_W_Sf, X_W_So, before, rolling_angle, &eta);",
           "{\n"
           "          const Eigen::VectorXd heap = Eigen::VectorXd::Constant(5, rolling_angle);\n"
           "          RemoveRollingWork(charted, X_W_Sf, X_W_So, before, heap(4), &eta);\n"
           "        }",
           PLUGIN_TIERS, "an Eigen::VectorXd allocated on the passive_rolling path"),
    mutant("A4", "plugin adapter", "plugin/mujoco/config.cc",
           'if (c.fmax < c.fmin) e.Fail("fmax", e.Raw("fmax"), "must not be below fmin");', "",
           [PLUGIN_UNIT], "fmax below fmin accepted"),
    mutant("A5", "plugin adapter", "plugin/mujoco/contact_plugin.cc",
           "relative_velocity.tail<3>() = R_Cf.transpose() * (motion_o.w - motion_f.w);",
           "relative_velocity.tail<3>() = R_Cf.transpose() * (motion_o.w + motion_f.w);",
           PLUGIN_TIERS, "spring damping on the sum of the angular velocities"),
    mutant("A6", "plugin adapter", "plugin/mujoco/contact_plugin.cc",
           "*psi = WrapAngle(*psi + best_change.theta);", "*psi = WrapAngle(*psi - best_change.theta);",
           [SURFACES] + PLUGIN_TIERS, "a chart switch turns psi the wrong way"),
    mutant("A7", "plugin adapter", "plugin/mujoco/implicit_integration.cc",
           "for (int i = 0; i < 9; ++i) body.R[i] = d->xmat[9 * access.body + i];",
           "for (int i = 0; i < 9; ++i) body.R[i] = d->xmat[9 * access.body + (i % 3) * 3 + i / 3];",
           PLUGIN_TIERS, "the free-body contact's factored Jacobian with the body's rotation transposed"),
    mutant("A8", "plugin adapter", "plugin/physics/implicit_step.cc",
           "top[3 + j] -= s * y.P[k][j];", "top[3 + j] += s * y.P[k][j];",
           PLUGIN_TIERS, "the factored free-body block's upper right (-T [r]_x R) with its sign flipped"),
    # Force distribution (controller/distribution).
    mutant("D1", "distribution", "controller/distribution/force_distribution.cc",
           "fbar_p = fbar_hat + work_m2_;", "fbar_p = fbar_hat - work_m2_;",
           [DISTRIBUTION] + CONTROLLER_TIERS, "particular solution with a preload: correction subtracted"),
    mutant("D2", "distribution", "controller/distribution/force_distribution.cc",
           "for (Index k = 0; k < nv_; ++k) work_nv2_(k) = column_scale_(perm(k)) * FB(perm(k));",
           "for (Index k = 0; k < nv_; ++k) work_nv2_(k) = FB(perm(k));",
           [DISTRIBUTION] + CONTROLLER_TIERS, "weighted right inverse without the column scaling"),
    mutant("D4", "distribution", "controller/linalg/block_arrow_cholesky.cc",
           "SubtractScaled(a, mk + c, hub, nh - c);",
           "SubtractScaled(-a, mk + c, hub, nh - c);",
           [["linalg_test"]] + [DISTRIBUTION] + CONTROLLER_TIERS,
           "block-arrow Cholesky: the blocks' Schur complement added to the hub"),
    mutant("D3", "distribution", "controller/distribution/force_distribution.cc",
           "fbar.noalias() += E_.leftCols(e_) * y;  // eq. 2.48", "fbar.noalias() -= E_.leftCols(e_) * y;",
           [DISTRIBUTION] + CONTROLLER_TIERS, "internal forces subtracted in the composition (eq. 2.48)"),
    # Barrier optimizer (controller/optimizer).
    mutant("O1", "optimizer", "controller/optimizer/barrier_optimizer.cc",
           "curvature += w * v.first * alpha;", "curvature += w * v.first;",
           [OPTIMIZER] + CONTROLLER_TIERS, "barrier Hessian: friction curvature without its factor alpha"),
    mutant("O2", "optimizer", "controller/optimizer/barrier_problem.cc",
           "alpha_(j) = 1.0 / std::hypot(1.0, limits.mu);", "alpha_(j) = 1.0 / (1.0 + limits.mu);",
           [OPTIMIZER] + CONTROLLER_TIERS, "friction-cone coefficient 1/(1+mu) for 1/sqrt(1+mu^2)"),
    mutant("O3", "optimizer", "controller/optimizer/barrier_optimizer.cc",
           "if (trial <= cost - options_.armijo * tau * lambda2) {",
           "if (trial <= cost + options_.armijo * tau * lambda2) {",
           [OPTIMIZER] + CONTROLLER_TIERS, "line search accepts a rise of the cost"),
    mutant("O4", "optimizer", "controller/optimizer/barrier_optimizer.cc",
           "if (!std::isfinite(cost) || !grad_.allFinite() || !NewtonDirection()) {\n      status = BarrierStatus::kNumericalFailure;",
           "if (!std::isfinite(cost) || !grad_.allFinite() || !NewtonDirection()) {\n      status = BarrierStatus::kLineSearchFailed;",
           [OPTIMIZER] + CONTROLLER_TIERS, "a non-finite cost reported as a line-search failure"),
    mutant("O5", "optimizer", "controller/optimizer/barrier_function.h",
           "b_(4.0 / (kappa * kappa * kappa)),", "b_(3.0 / (kappa * kappa * kappa)),",
           [OPTIMIZER] + CONTROLLER_TIERS, "barrier extension: slope coefficient b"),
    # Controller (controller/mujoco, controller/checks, controller/trajectory).
    mutant("C1", "controller", "controller/mujoco/control_update.cc",
           "rhs_ += Jdot_qdot_;", "rhs_ -= Jdot_qdot_;",
           CONTROLLER_TIERS, "J_c' q' with the wrong sign in the hand's reference acceleration"),
    mutant("C2", "controller", "controller/mujoco/contact_jacobian.cc",
           "Jc(i, dof) = k < 3 ? R_W_C.col(k).dot(v) : R_W_C.col(k - 3).dot(w);",
           "Jc(i, dof) = k < 3 ? R_W_C.row(k).transpose().dot(v) : R_W_C.col(k - 3).dot(w);",
           CONTROLLER_TIERS, "contact Jacobian with the transposed contact frame"),
    mutant("C3", "controller", "controller/mujoco/control_update.cc",
           "if (m_->actuator_ctrllimited[a]) {", "if (false) {",
           CONTROLLER_TIERS, "the motor command is not clamped to its ctrlrange"),
    mutant("C4", "controller", "controller/checks/force_margins.cc",
           "bounds.mu * p_n - p_t;", "p_n - bounds.mu * p_t;",
           CONTROLLER_TIERS, "friction margin formula"),
    mutant("C5", "controller", "controller/mujoco/control_update.cc",
           "const Vec5 eta = in.contacts[j].eta + h * in.contacts[j].eta_dot;",
           "const Vec5 eta = in.contacts[j].eta;",
           CONTROLLER_TIERS, "J_c' q' without the rolling of the contact frames"),
    mutant("C6", "controller", "controller/mujoco/control_update.cc",
           "(t_star - law.preload - law.damping * in.tendon_velocity(h))",
           "(t_star - law.preload + law.damping * in.tendon_velocity(h))",
           CONTROLLER_TIERS, "motor command: sign of the tendon damping"),
    mutant("C7", "controller", "controller/mujoco/control_update.cc",
           "PoseError(Vec3(qpos[0], qpos[1], qpos[2]) + tau * v, quat, ref, &e_p, &e_w);",
           "PoseError(Vec3(qpos[0], qpos[1], qpos[2]), quat, ref, &e_p, &e_w);",
           CONTROLLER_TIERS, "delay=period: the position not predicted to t + tau"),
    mutant("C8", "controller", "controller/trajectory/object_trajectory.cc",
           "return {t3 * (10.0 - 15.0 * tau + 6.0 * t2),", "return {t3 * (10.0 - 15.0 * tau + 5.0 * t2),",
           [TRAJECTORY] + CONTROLLER_TIERS, "minimum-jerk profile coefficient"),
    mutant("C9", "controller", "controller/mujoco/plant_monitor.cc",
           'worst_contact_.Consider(contacts_[j].module, "contact", c.name(), "module (f_max - |p|)", d->time);', "",
           CONTROLLER_TIERS, "the monitor forgets the force-module bound"),
    # Command-line program (cli/).
    mutant("L1", "cli", "cli/simulate_command.cc",
           "ro.camera.azimuth = o.azimuth;", "ro.camera.azimuth = o.elevation;",
           [CLI], "--azimuth takes --elevation's value"),
    mutant("L2", "cli", "cli/simulate_command.cc",
           "ro.camera.lookat = o.lookat;", "",
           [CLI], "--lookat ignored"),
    mutant("L3", "cli", "cli/simulate_command.cc",
           "ro.camera.distance = o.distance;", "",
           [CLI], "--distance ignored"),
    mutant("L4", "cli", "cli/simulate_command.cc",
           "renderer->vis_options().flags[mjVIS_CONTACTFORCE] = o.no_forces ? 0 : 1;",
           "renderer->vis_options().flags[mjVIS_CONTACTFORCE] = 1;",
           [CLI], "--no-force-arrows ignored"),
    mutant("L5", "cli", "cli/simulate_command.cc",
           "if (!o.no_tendons) {", "if (true) {",
           [CLI], "--no-tendon-colors ignored"),
    mutant("L6", "cli", "cli/simulate_command.cc",
           "if (!o.no_text) {", "if (true) {",
           [CLI], "--no-text ignored"),
    mutant("L7", "cli", "cli/simulate_command.cc",
           "ModelSession session(o.model, !o.no_controller, o.set);", "ModelSession session(o.model, true, o.set);",
           [CLI], "--no-controller ignored"),
    mutant("L8", "cli", "cli/simulation_log.cc",
           "r.position_error * 1e3, r.orientation_error * 180.0 / M_PI, r.iterations, r.commanded_margin);",
           "r.position_error * 1e3, r.orientation_error, r.iterations, r.commanded_margin);",
           [CLI], "log column orientation_error_deg in radians"),
    mutant("L9", "cli", "cli/simulate_command.cc",
           'std::printf("smallest tendon margin:  %+.4g N at %s (t = %.3f s)\\n", monitor.worst_tendon().value,',
           'std::printf("smallest tendon margin:  %+.4g N at %s (t = %.3f s)\\n", monitor.worst_contact().value,',
           [CLI], "summary: the tendon margin line prints the contact margin"),
    mutant("L10", "cli", "cli/simulation_log.cc",
           "std::hypot(c.force()(0), c.force()(1)), c.force()(5),", "std::abs(c.force()(0)), c.force()(5),",
           [CLI], "log column pt: one tangential component instead of |p_t|"),
    # Waypoint trajectories (controller/trajectory/waypoint_trajectory.cc).
    mutant("W1", "trajectory", "controller/trajectory/waypoint_trajectory.cc",
           "ref.dw_B = J_r * ddr + dJ_r * dr;", "ref.dw_B = J_r * ddr;",
           [TRAJECTORY, CONTROL_UNIT], "the waypoint reference's angular acceleration loses J_r' r'"),
    mutant("W2", "trajectory", "controller/trajectory/waypoint_trajectory.cc",
           "const double H = 10.0 * u3 - 15.0 * u4 + 6.0 * u5,", "const double H = 10.0 * u3 - 15.0 * u4 + 5.0 * u5,",
           [TRAJECTORY, CONTROL_UNIT], "the waypoint segments' quintic blend coefficient"),
    # Verdicts, overrides and the controller's attachment (controller/mujoco/run_checks.cc, cli/).
    mutant("V1", "verdict", "controller/mujoco/run_checks.cc",
           "if (bound) Record(CheckKind::kTendonBound,", "if (false) Record(CheckKind::kTendonBound,",
           [CLI], "the verdict ignores tendon bounds"),
    mutant("V2", "verdict", "controller/mujoco/run_checks.cc",
           "if (dp > 0.0) Record(CheckKind::kTracking,", "if (dp > 1.0) Record(CheckKind::kTracking,",
           [CLI], "the position tolerance is 1 m too loose"),
    mutant("V3", "verdict", "cli/simulate_command.cc",
           "  return kExitFailedCheck;\n}\n\n}  // namespace biomorph", "  return kExitOk;\n}\n\n}  // namespace biomorph",
           [CLI], "a failed run exits 0"),
    mutant("V4", "verdict", "cli/analyze_command.cc",
           "const bool feasible = smallest.value >= 0.0;", "const bool feasible = r.ok;",
           [CLI], "analyze calls every successful update feasible"),
    mutant("V5", "verdict", "controller/mujoco/hand_controller.cc",
           "  if (!reset_ || d->time < last_time_) Reset(d);\n  last_time_ = d->time;\n  if (d->time + 1e-9 < next_update_)",
           "  last_time_ = d->time;\n  if (d->time + 1e-9 < next_update_)",
           [CONTROL_UNIT], "the controller no longer attaches itself to the state it steps"),
    mutant("V6", "verdict", "controller/mujoco/hand_controller.cc",
           "    diverged_ = true;\n    return false;", "    return true;",
           [CONTROL_UNIT, CLI], "a diverged step is reported as a good one"),
    mutant("V7", "verdict", "plugin/mujoco/model_loader.cc",
           "const size_t dot = text.rfind('.', eq);", "const size_t dot = text.find('.');",
           [PLUGIN_UNIT], "--set splits ELEMENT.KEY at the first dot"),
    mutant("V8", "verdict", "cli/model_session.cc",
           "const double excess = difference - (0.01 + 0.01 * std::abs(requested));",
           "const double excess = difference - 10.0;",
           [CLI], "the stale-preload warning needs 10 N"),
]


def run(command, cwd=None, timeout=None, quiet=True):
    """Runs command; returns (exit code, combined output). A timeout gives code None."""
    try:
        p = subprocess.run(command, cwd=cwd, timeout=timeout, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                           text=True, errors="replace")
    except subprocess.TimeoutExpired as e:
        out = e.stdout or ""
        return None, out if isinstance(out, str) else out.decode(errors="replace")
    if not quiet:
        sys.stdout.write(p.stdout)
    return p.returncode, p.stdout


def log(message):
    print(message, flush=True)


class Tree:
    """The scratch copy of the sources and its build folder."""

    def __init__(self, scratch, rev, python, jobs):
        self.scratch = scratch
        self.src = os.path.join(scratch, "src")
        self.build = os.path.join(scratch, "build")
        self.rev = rev
        self.python = python
        self.jobs = jobs
        self.executables = {}  # target name -> path

    def prepare(self):
        if not os.path.isdir(self.src):
            os.makedirs(self.src)
            archive = subprocess.run(["git", "-C", ROOT, "archive", self.rev], check=True, stdout=subprocess.PIPE).stdout
            subprocess.run(["tar", "-x", "-C", self.src], input=archive, check=True)
            log(f"copied {self.rev} to {self.src}")
        else:
            self.restore()
        if not os.path.exists(os.path.join(self.build, "CMakeCache.txt")):
            code, out = run(["cmake", "-S", self.src, "-B", self.build, "-DCMAKE_BUILD_TYPE=Release",
                             f"-DBIOMORPH_PYTHON={self.python}", "-DBIOMORPH_BUILD_BENCH=OFF",
                             "-DBIOMORPH_BUILD_PYTHON=OFF", "-DBIOMORPH_UNITY_BUILD=OFF"])
            if code != 0:
                sys.exit("configure failed:\n" + out)
        start = time.time()
        log("building the unmutated tree (once) ...")
        code, out = run(["cmake", "--build", self.build, f"-j{self.jobs}"])
        if code != 0:
            sys.exit("the unmutated tree does not build:\n" + out[-4000:])
        log(f"built in {time.time() - start:.0f} s")

    def restore(self):
        """Rewrites every file of the copy that differs from the rev (a run stopped mid-mutant leaves
        one mutated); the others keep their times, so the build stays incremental."""
        listing = subprocess.run(["git", "-C", ROOT, "ls-tree", "-r", self.rev], check=True, stdout=subprocess.PIPE,
                                 text=True).stdout
        for line in listing.splitlines():
            meta, path = line.split("\t", 1)
            _, kind, blob = meta.split()
            if kind != "blob":
                continue
            local = os.path.join(self.src, path)
            content = open(local, "rb").read() if os.path.exists(local) else None
            if content is None or hashlib.sha1(b"blob %d\0" % len(content) + content).hexdigest() != blob:
                original = subprocess.run(["git", "-C", ROOT, "cat-file", "blob", blob], check=True,
                                          stdout=subprocess.PIPE).stdout
                with open(local, "wb") as f:
                    f.write(original)
                log(f"restored {path} from {self.rev}")

    def executable(self, target):
        if target not in self.executables:
            found = None
            for folder, _, files in os.walk(os.path.join(self.build, "tests")):
                if target in files and os.access(os.path.join(folder, target), os.X_OK):
                    found = os.path.join(folder, target)
                    break
            self.executables[target] = found
        return self.executables[target]

    def existing(self, targets):
        return [t for t in targets if self.executable(t)]

    def build_targets(self, targets, timeout):
        return run(["cmake", "--build", self.build, f"-j{self.jobs}", "--target"] + targets, timeout=timeout)

    def test_names(self, targets):
        """The gtest names of the targets' tests (Suite.Test), from the executables themselves."""
        names = []
        for target in targets:
            code, out = run([self.executable(target), "--gtest_list_tests"], timeout=60)
            if code != 0:
                continue
            suite = None
            for line in out.splitlines():
                if not line.strip() or line.startswith("Running main"):
                    continue
                if not line.startswith(" "):
                    suite = line.split("#")[0].strip()
                elif suite:
                    names.append(suite + line.split("#")[0].strip())
        return names

    def ctest(self, names, timeout):
        """Runs the named ctest tests; returns (passed, failed names, output)."""
        if not names:
            return True, [], ""
        # ctest names a value- or type-parameterized test "Suite.Test/Name  # GetParam() = ...".
        pattern = "^(" + "|".join(re.escape(n) for n in names) + ")(  # .*)?$"
        code, out = run(["ctest", "--test-dir", self.build, "-R", pattern, f"-j{self.jobs}", "--stop-on-failure",
                         "--timeout", str(timeout), "--output-on-failure"], timeout=None)
        # "  12 - Suite.Test (Failed)"; a parameterized test's name goes on with "  # GetParam() = ...".
        failed = [name.split("  #")[0] for name, why in
                  re.findall(r"^\s*\d+ - (.+) \(([^()]*)\)\s*$", out, flags=re.M) if why not in ("Not Run", "Disabled")]
        if code != 0 and not failed:
            failed = ["(ctest exit code %s)" % code]
        return code == 0, failed, out


def select(args):
    chosen = MUTANTS
    if args.only:
        chosen = [m for m in MUTANTS if m["id"] in args.only]
        unknown = set(args.only) - {m["id"] for m in chosen}
        if unknown:
            sys.exit("unknown mutants: " + " ".join(sorted(unknown)))
    return chosen


def apply(tree, m):
    """Plants the mutant; returns (path, original text), or (None, reason) if it does not apply."""
    path = os.path.join(tree.src, m["path"])
    if not os.path.exists(path):
        return None, f"{m['path']} does not exist"
    with open(path) as f:
        original = f.read()
    count = original.count(m["old"])
    if count != 1:
        return None, f"the text to replace occurs {count} times in {m['path']}"
    with open(path, "w") as f:
        f.write(original.replace(m["old"], m["new"]))
    return path, original


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--rev", default="HEAD", help="the commit whose tree and tests are mutated (default HEAD)")
    parser.add_argument("--scratch", help="scratch folder (default /tmp/biomorph_mutate/<rev>)")
    parser.add_argument("--python", help="the Python with the pinned mujoco wheel (default: the one of build/)")
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--only", nargs="+", metavar="ID", help="run only these mutants")
    parser.add_argument("--list", action="store_true", help="print the mutants and exit")
    parser.add_argument("--check", action="store_true",
                        help="check that every mutant applies to this working tree (its text occurs once) and exit")
    parser.add_argument("--test-timeout", type=int, default=900, help="seconds per test (default 900)")
    parser.add_argument("--json", help="also write the results to this file")
    args = parser.parse_args()
    chosen = select(args)
    if args.list:
        for m in chosen:
            print(f"{m['id']:4} {m['area']:15} {m['path']:48} {m['what']}")
        print(f"{len(chosen)} mutants")
        return 0
    if args.check:
        bad = 0
        for m in chosen:
            count = open(os.path.join(ROOT, m["path"])).read().count(m["old"])
            if count != 1:
                print(f"{m['id']}: the text to replace occurs {count} times in {m['path']}")
                bad += 1
        print(f"{len(chosen) - bad}/{len(chosen)} mutants apply")
        return 1 if bad else 0
    if os.nice(0) < 10:
        os.nice(10 - os.nice(0))  # the machine is shared: build and test at low priority

    rev = subprocess.run(["git", "-C", ROOT, "rev-parse", "--short", args.rev], check=True, stdout=subprocess.PIPE,
                         text=True).stdout.strip()
    python = args.python
    if not python:
        cache = os.path.join(ROOT, "build", "CMakeCache.txt")
        if os.path.exists(cache):
            found = re.search(r"^BIOMORPH_PYTHON:FILEPATH=(.*)$", open(cache).read(), flags=re.M)
            python = found.group(1) if found else None
        python = python or os.path.join(ROOT, ".venv", "bin", "python")
    tree = Tree(args.scratch or os.path.join("/tmp/biomorph_mutate", rev), rev, python, args.jobs)
    started = time.time()
    tree.prepare()

    # Every selected test must pass on the unmutated tree (else a "kill" would mean nothing).
    all_targets = sorted({t for m in chosen for tier in m["tiers"] for t in tier})
    missing = [t for t in all_targets if not tree.executable(t)]
    if missing:
        log("not in this tree (skipped): " + " ".join(missing))
    baseline_names = tree.test_names(tree.existing(all_targets))
    ok, failed, out = tree.ctest(baseline_names, args.test_timeout)
    if not ok:
        sys.exit("the unmutated tree fails " + ", ".join(failed) + ":\n" + out[-4000:])
    log(f"baseline: {len(baseline_names)} tests pass ({time.time() - started:.0f} s so far)")

    results = []
    for m in chosen:
        t0 = time.time()
        path, original = apply(tree, m)
        result = {"id": m["id"], "area": m["area"], "what": m["what"], "status": "survived", "killed_by": []}
        if path is None:
            result.update(status="inapplicable", reason=original, seconds=0)
            results.append(result)
            log(f"{m['id']:4} {m['area']:15} inapplicable: {original}")
            continue
        try:
            for tier in m["tiers"]:
                targets = tree.existing(tier)
                if not targets:
                    continue
                code, out = tree.build_targets(targets, timeout=3600)
                if code != 0:
                    result["status"] = "stillborn"
                    result["build_output"] = out[-2000:]
                    break
                passed, failed, _ = tree.ctest(tree.test_names(targets), args.test_timeout)
                if not passed:
                    result["status"] = "killed"
                    result["killed_by"] = failed
                    break
        finally:
            time.sleep(1.0)  # a new mtime for the restored file, after the mutant's objects
            with open(path, "w") as f:
                f.write(original)
        result["seconds"] = round(time.time() - t0)
        results.append(result)
        detail = ", ".join(result["killed_by"]) if result["status"] == "killed" else ""
        log(f"{m['id']:4} {m['area']:15} {result['status']:9} {result['seconds']:5d} s  {m['what']}"
            + (f"  <- {detail}" if detail else ""))

    scored = [r for r in results if r["status"] in ("killed", "survived")]
    killed = [r for r in scored if r["status"] == "killed"]
    minutes = (time.time() - started) / 60.0
    log(f"\nmutation score {len(killed)}/{len(scored)} ({100.0 * len(killed) / max(len(scored), 1):.0f}%) on {rev}, "
        f"{minutes:.0f} min")
    for r in results:
        if r["status"] != "killed":
            log(f"  {r['status']}: {r['id']} {r['what']}")
    if args.json:
        with open(args.json, "w") as f:
            json.dump({"rev": rev, "minutes": round(minutes, 1), "killed": len(killed), "scored": len(scored),
                       "results": results}, f, indent=2)
    return 0


if __name__ == "__main__":
    sys.exit(main())
