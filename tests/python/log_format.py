"""The CLI's log rows (cli/simulation_log.cc) written from the Python package's queries: the same
columns with the same printf formats, so that the two logs compare as text."""

import math

import numpy as np


def header(plant):
    columns = ["time", "px", "py", "pz", "qw", "qx", "qy", "qz", "ref_px", "ref_py", "ref_pz", "ref_qw", "ref_qx",
               "ref_qy", "ref_qz", "position_error_mm", "orientation_error_deg", "iterations", "commanded_margin"]
    columns += [f"tension:{n}" for n in plant.tendon_names]
    for n in plant.contact_names:
        columns += [f"{k}:{n}" for k in ("pn", "pt", "spin", "margin_normal", "margin_friction", "margin_module")]
    return ",".join(columns)


def row(model, data, controller, plant, monitor):
    """One row after monitor.observe(data), as SimulationLog::WriteRow prints it."""
    fields = ["%.6f" % data.time]
    if controller is not None:
        adr = model.jnt_qposadr[model.body_jntadr[controller.object_body]]
        r = controller.report
        q = data.qpos[adr:adr + 7]
        values = list(q) + list(r.reference_position) + list(r.reference_quaternion)
        fields += ["%.9g" % v for v in values]
        fields += ["%.6g" % (r.position_error * 1e3), "%.6g" % (r.orientation_error * 180.0 / math.pi),
                   "%d" % r.iterations, "%.6g" % r.commanded_margin]
    fields += ["%.6g" % t for t in plant.tensions(data)]
    forces = plant.contact_forces(data)
    margins = monitor.margins
    for k in range(plant.num_contacts):
        f = forces[k]
        fields += ["%.6g" % v for v in (f[2], np.hypot(f[0], f[1]), f[5], margins["contact_normal"][k],
                                       margins["contact_friction"][k], margins["contact_module"][k])]
    return ",".join(fields)
