"""The rolling valley (tests/plugin/rolling_valley_scene.h) reduced to two linear dofs, to tell
what grows under the plugin's implicit forms (plugin/README.md "Integration").

The ball's horizontal position x and its rotation theta (m = 30 g, r = 2 cm, I = 2/5 m r^2). The
contact's tangential spring K_t (damping D_t) acts on the slip x - r theta, integrated by the
plugin's correction of MuJoCo's semi-implicit Euler step, (I.1) `backward_euler` or (I.2)
`implicit`, with J = [1, -r]. The valley's restoring force, the preload m g turning with the
contact normal, stays explicit; the normal is the one at the anchor, which the evaluation rolls
along with the ball's rotation, so it acts on x through theta: f_x = -(m g / l) r theta (l = 1 mm,
the centre's path radius), a coupling that is not symmetric. `--coupling x` takes it through x
instead (f_x = -(m g / l) x, symmetric); `--geometric-in-A` puts the (non-symmetric) geometric
stiffness into the implicit matrix as well (solved by LU here; the plugin's A has no such term).

The figure is the sweep's (bench/plugin/rolling_valley_sweep): the largest |x| over 8000 steps
relative to the explicit scheme's bound, at timesteps given as fractions of the rolling mode's
explicit edge h* = 2 / omega, omega^2 = (5/7) g / l. Being linear, the model grows without the
limit cycle the plugin's nonlinear scene reaches.

    .venv/bin/python scripts/rolling_valley_model.py [--coupling theta|x] [--geometric-in-A]
"""
import argparse

import numpy as np

M_BALL, R_BALL, G, L_PATH = 0.03, 0.02, 9.81, 1e-3
INERTIA = 0.4 * M_BALL * R_BALL**2
OMEGA = np.sqrt(5.0 / 7.0 * G / L_PATH)
EDGE = 2.0 / OMEGA
SPEED = 1e-8


def peak_over_bound(k_t, d_t, factor, form, coupling, geometric_in_a, steps=8000):
    h = factor * EDGE
    mass = np.diag([M_BALL, INERTIA])
    jac = np.array([[1.0, -R_BALL]])
    k_q, d_q = k_t * jac.T @ jac, d_t * jac.T @ jac
    k_g = (M_BALL * G / L_PATH) * (np.array([[0.0, R_BALL], [0.0, 0.0]]) if coupling == "theta"
                                   else np.array([[1.0, 0.0], [0.0, 0.0]]))
    k_a = k_q + (k_g if geometric_in_a else 0.0)
    a = mass + h * d_q + h * h * k_a
    q = np.zeros(2)
    v = np.array([SPEED, SPEED / R_BALL])  # rolling at the bottom
    peak = 0.0
    for _ in range(steps):
        f = -k_q @ q - d_q @ v - k_g @ q
        dv_exp = h * np.linalg.solve(mass, f)
        rhs = mass @ dv_exp
        if form == "backward_euler":
            rhs -= h * h * k_a @ v
        v = v + np.linalg.solve(a, rhs)
        q = q + h * v
        peak = max(peak, abs(q[0]))
        if not np.isfinite(peak) or peak > 0.1:
            return float("inf")  # past 1e8 of the bound: printed as such
    bound = SPEED / OMEGA / np.sqrt(1.0 - (OMEGA * h) ** 2 / 4.0)
    return peak / bound


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--coupling", choices=["theta", "x"], default="theta")
    parser.add_argument("--geometric-in-A", dest="geometric_in_a", action="store_true")
    args = parser.parse_args()
    factors = [0.1, 0.3, 0.45, 0.48, 0.5, 0.52, 0.6, 0.9]
    print("coupling through %s%s; omega = %.2f rad/s, h* = %.2f ms" %
          (args.coupling, ", geometric stiffness in A" if args.geometric_in_a else "", OMEGA, 1e3 * EDGE))
    print("| form, K_t (N/m) | " + " | ".join("%g" % f for f in factors) + " |")
    print("| --- |" + " --- |" * len(factors))
    for form in ["implicit", "backward_euler"]:
        for k_t in [1e6, 1e5, 1e4]:
            row = [peak_over_bound(k_t, 5.0, f, form, args.coupling, args.geometric_in_a) for f in factors]
            print("| `%s`, %g | " % (form, k_t) + " | ".join("> 1e8" if x == float("inf") else "%.3g" % x for x in row) + " |")


if __name__ == "__main__":
    main()
