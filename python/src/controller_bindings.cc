// biomorph.HandController: the thesis's hand controller stepping a mujoco.MjData in closed loop
// (HandController, controller/mujoco/hand_controller.h), and its report.
#include "python/src/bindings.h"

#include <memory>
#include <string>

#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include "controller/mujoco/controller_settings.h"
#include "controller/mujoco/hand_controller.h"
#include "python/src/mujoco_objects.h"

namespace biomorph::python {
namespace {

// The rows t, x, y, z, rx, ry, rz of an (n, 7) array (s, m, deg: the waypoints key's units) as
// validated waypoints; ValueError naming the row and the problem.
std::vector<Waypoint> WaypointsOf(const py::object& rows) {
  const auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(rows);
  if (!a || a.ndim() != 2 || a.shape(1) != 7) {
    throw py::value_error("waypoints must be an (n, 7) array of rows t, x, y, z, rx, ry, rz (s, m, deg)");
  }
  std::vector<Waypoint> out(a.shape(0));
  for (py::ssize_t k = 0; k < a.shape(0); ++k) {
    out[k].t = a.at(k, 0);
    out[k].p_O0O_W = Vec3(a.at(k, 1), a.at(k, 2), a.at(k, 3));
    out[k].r_O0O = Vec3(a.at(k, 4), a.at(k, 5), a.at(k, 6)) * (M_PI / 180.0);
  }
  if (const auto problem = FindWaypointProblem(out)) {
    const std::string which = problem->index < 0 ? "" : "row " + std::to_string(problem->index) + " ";
    throw py::value_error("waypoints: " + which + problem->problem);
  }
  return out;
}

// A controller bound to the Python model whose mjModel it reads (kept alive with it).
struct PyController {
  py::object model;
  std::unique_ptr<HandController> controller;

  PyController(py::object model_, const std::string& model_path, const py::object& delay, const py::object& worker,
               const py::object& waypoints)
      : model(std::move(model_)) {
    const mjModel* m = ModelOf(model, "model");
    if (!HasControllerConfig(m, model_path)) {
      throw py::value_error((model_path.empty() ? std::string("model") : model_path) + ": no <custom><text name=\"" +
                            kControllerElement + "\"> element configures the controller");
    }
    ControllerSettings settings = ReadControllerSettings(m, model_path);
    if (!delay.is_none()) {
      const std::string value = delay.cast<std::string>();
      if (value == "none") {
        settings.delay = CommandDelay::kNone;
      } else if (value == "period") {
        settings.delay = CommandDelay::kPeriod;
      } else {
        throw py::value_error("delay must be 'none' or 'period', not '" + value + "'");
      }
    }
    if (!worker.is_none()) settings.worker = worker.cast<bool>();
    if (!waypoints.is_none()) settings.waypoints = WaypointsOf(waypoints);
    controller = std::make_unique<HandController>(m, settings, model_path);
  }
  const mjModel* m() const { return ModelOf(model, "model"); }
  mjData* data(const py::handle& d) const { return DataOf(d, model, "data"); }
};

py::dict SettingsDict(const ControllerSettings& s) {
  py::dict out;
  out["object"] = s.object;
  out["rate"] = s.rate;
  out["kp"] = s.kp;
  out["kv"] = s.kv;
  out["kappa"] = s.kappa;
  out["beta"] = s.beta;
  out["internal"] = s.internal == InternalForceMode::kOptimize ? "optimize" : "zero";
  out["warm_start"] = s.warm_start;
  out["delay"] = s.delay == CommandDelay::kNone ? "none" : "period";
  out["worker"] = s.worker;
  out["start"] = s.trajectory.start;
  out["duration"] = s.trajectory.duration;
  out["translation"] = std::vector<double>(s.trajectory.translation_W.data(), s.trajectory.translation_W.data() + 3);
  out["axis"] = std::vector<double>(s.trajectory.axis_B.data(), s.trajectory.axis_B.data() + 3);
  out["angle_deg"] = s.trajectory.angle * 180.0 / M_PI;
  out["jdot_step"] = s.jdot_step;
  py::array_t<double> rows({static_cast<py::ssize_t>(s.waypoints.size()), py::ssize_t{7}});
  auto r = rows.mutable_unchecked<2>();
  for (size_t k = 0; k < s.waypoints.size(); ++k) {
    const Waypoint& w = s.waypoints[k];
    const Vec3 r_deg = w.r_O0O * (180.0 / M_PI);
    const double row[7] = {w.t, w.p_O0O_W.x(), w.p_O0O_W.y(), w.p_O0O_W.z(), r_deg.x(), r_deg.y(), r_deg.z()};
    for (int i = 0; i < 7; ++i) r(k, i) = row[i];
  }
  out["waypoints"] = rows;
  return out;
}

}  // namespace

void BindController(py::module_& m) {
  m.def("has_controller", [](const py::handle& model) { return HasControllerConfig(ModelOf(model, "model")); },
        py::arg("model"), "True if the model has a biomorph:controller element");
  py::class_<ControlReport>(m, "ControlReport", "What the last control update did (HandController.report).")
      .def_readonly("time", &ControlReport::time, "simulated time of the update (s)")
      .def_readonly("updates", &ControlReport::updates, "completed updates since reset (failed ones not counted)")
      .def_readonly("attempts", &ControlReport::attempts, "updates run since reset, failed ones included")
      .def_readonly("position_error", &ControlReport::position_error, "|p - p_r| of the object (m)")
      .def_readonly("orientation_error", &ControlReport::orientation_error, "angle of R_r^T R (rad)")
      .def_readonly("internal_dimension", &ControlReport::internal_dimension, "dim E, the internal forces")
      .def_readonly("iterations", &ControlReport::iterations, "barrier optimizer Newton steps")
      .def_readonly("commanded_margin", &ControlReport::commanded_margin,
                    "smallest bound margin of the commanded forces (N)")
      .def_readonly("clamped_motors", &ControlReport::clamped_motors, "motor commands clipped to their ctrlrange")
      .def_readonly("ok", &ControlReport::ok, "False: the update failed (see message) and left the motors alone")
      .def_readonly("message", &ControlReport::message, "the last warning or failure, '' if none")
      .def_property_readonly("optimizer_status", [](const ControlReport& r) { return std::string(ToString(r.optimizer_status)); })
      .def_property_readonly("worst_constraint",
                             [](const ControlReport& r) {
                               return py::make_tuple(std::string(ToString(r.worst.kind)), r.worst.index);
                             },
                             "(kind, index) of the constraint attaining commanded_margin")
      .def_property_readonly("reference_position",
                             [](const ControlReport& r) {
                               const Vec3 p = r.reference.X_WO.translation();
                               return py::array_t<double>(3, p.data());
                             },
                             "(3,) reference position of the object origin, world frame (m)")
      .def_property_readonly("reference_quaternion",
                             [](const ControlReport& r) {
                               const Eigen::Quaterniond q(r.reference.X_WO.linear());
                               const double wxyz[4] = {q.w(), q.x(), q.y(), q.z()};
                               return py::array_t<double>(4, wxyz);
                             },
                             "(4,) reference orientation (w, x, y, z), as MuJoCo's qpos")
      .def("__repr__", [](const ControlReport& r) {
        return "ControlReport(time=" + std::to_string(r.time) + ", updates=" + std::to_string(r.updates) +
               ", ok=" + (r.ok ? "True" : "False") + ", commanded_margin=" + std::to_string(r.commanded_margin) + ")";
      });

  py::class_<PyController>(m, "HandController", R"doc(
The thesis's hand controller on a model with biomorph's plugins, configured by the model's
biomorph:controller element: computed torque on the object, the force distribution and the
barrier optimizer for the internal forces; it writes the motor commands into data.ctrl.

    controller = biomorph.HandController(model)
    mujoco.mj_forward(model, data)
    controller.reset(data)          # the reference starts at data's object pose
    controller.step(data, 1000)     # 1000 physics steps in closed loop

delay and worker override the element's values ('none' | 'period'; worker: run a delayed update on
a background thread). waypoints, an (n, 7) array of rows t, x, y, z, rx, ry, rz (s; displacement
from the start position, world axes, m; rotation vector from the start orientation, body axes,
deg: the waypoints key's convention), replaces the element's reference: the trajectory runs in
C++, so it costs nothing per step. Several controllers (one per MjData) may run at once, in threads: step
releases the GIL.
)doc")
      .def(py::init<py::object, const std::string&, const py::object&, const py::object&, const py::object&>(),
           py::arg("model"), py::kw_only(), py::arg("model_path") = "", py::arg("delay") = py::none(),
           py::arg("worker") = py::none(), py::arg("waypoints") = py::none(),
           "HandController(model, *, model_path='', delay=None, worker=None, waypoints=None); model_path names the "
           "file in errors (and is the folder of a relative pose_file)")
      .def("reset",
           [](PyController& c, const py::handle& d) { c.controller->Reset(c.data(d)); }, py::arg("data"),
           "start the reference at data's object pose (call mujoco.mj_forward first) and schedule the first update")
      .def("step",
           [](PyController& c, const py::handle& d, long nstep) {
             if (nstep < 0) throw py::value_error("nstep must be >= 0, not " + std::to_string(nstep));
             mjData* data = c.data(d);
             const mjModel* model = c.m();
             py::gil_scoped_release release;
             for (long i = 0; i < nstep; ++i) c.controller->Step(model, data);
           },
           py::arg("data"), py::arg("nstep") = 1,
           "nstep physics steps in closed loop: mujoco.mj_step1, the control update when due, mujoco.mj_step2")
      .def("update",
           [](PyController& c, const py::handle& d) { return c.controller->Update(c.m(), c.data(d)); },
           py::arg("data"),
           "between mujoco.mj_step1 and mj_step2: run the update if due and write data.ctrl; True if it ran")
      .def("update_now",
           [](PyController& c, const py::handle& d) { c.controller->UpdateNow(c.m(), c.data(d)); },
           py::arg("data"), "run an update now (after mujoco.mj_forward) and write data.ctrl")
      .def_property_readonly("report", [](const PyController& c) { return c.controller->report(); },
                             "the last update's ControlReport (a copy)")
      .def_property_readonly("settings", [](const PyController& c) { return SettingsDict(c.controller->settings()); },
                             "the biomorph:controller settings in use (dict)")
      .def_property_readonly("latency", [](const PyController& c) { return c.controller->latency(); },
                             "command delay (s): 0, or 1/rate with delay='period'")
      .def_property_readonly("object_body", [](const PyController& c) { return c.controller->update().object_body(); },
                             "body id of the manipulated object");
}

}  // namespace biomorph::python
