// biomorph.HandController: the thesis's hand controller stepping a mujoco.MjData in closed loop
// (HandController, controller/mujoco/hand_controller.h), and its report.
#include "python/src/bindings.h"

#include <atomic>
#include <cmath>
#include <memory>
#include <stdexcept>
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

// A Python object that may be let go on any thread, with or without the GIL (the controller
// holds it in C++ objects that know nothing of Python).
struct GilObject {
  py::object object;
  explicit GilObject(py::object o) : object(std::move(o)) {}
  ~GilObject() {
    py::gil_scoped_acquire gil;
    object = py::object();
  }
};

// The first error a Python trajectory raised (written under the GIL, then `failed` set); step,
// update and update_now raise it as RuntimeError.
struct PythonTrajectoryError {
  std::atomic<bool> failed{false};
  std::string message;
};

// A trajectory of the caller's own in Python: evaluate(t) returns (position (3,), quaternion (4,)
// w x y z, v_W (3,), w_B (3,), a_W (3,), dw_B (3,)), the fields of ObjectReference. Each update
// calls it (twice with delay='period') on the calling thread (BeginReference), taking the GIL
// that step released; after an error it holds the last good reference and calls no more.
class PythonTrajectory final : public ObjectTrajectory {
 public:
  PythonTrajectory(py::object evaluate, std::shared_ptr<PythonTrajectoryError> error, const RigidTransform& X_WO0)
      : evaluate_(std::make_unique<GilObject>(std::move(evaluate))), error_(std::move(error)) {
    last_.X_WO = X_WO0;
  }

  ObjectReference Evaluate(double t) const override {
    if (error_->failed) return last_;
    py::gil_scoped_acquire gil;
    try {
      const py::tuple values = evaluate_->object(t);
      if (values.size() != 6) throw py::value_error("must return 6 values, got " + std::to_string(values.size()));
      const char* names[6] = {"position", "quaternion", "v_W", "w_B", "a_W", "dw_B"};
      double x[6][4];
      for (int i = 0; i < 6; ++i) {
        const py::ssize_t n = i == 1 ? 4 : 3;
        const auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(values[i]);
        if (!a || a.size() != n) {
          throw py::value_error(std::string("must return ") + names[i] + " of " + std::to_string(n) + " numbers");
        }
        for (py::ssize_t k = 0; k < n; ++k) {
          x[i][k] = a.data()[k];
          if (!std::isfinite(x[i][k])) throw py::value_error(std::string("returned a non-finite ") + names[i]);
        }
      }
      const Eigen::Quaterniond q(x[1][0], x[1][1], x[1][2], x[1][3]);
      if (!(std::abs(q.norm() - 1.0) <= 1e-6)) throw py::value_error("returned a quaternion that is not unit");
      ObjectReference r;
      r.X_WO.translation() = Vec3(x[0][0], x[0][1], x[0][2]);
      r.X_WO.linear() = q.normalized().toRotationMatrix();
      r.v_W = Vec3(x[2][0], x[2][1], x[2][2]);
      r.w_B = Vec3(x[3][0], x[3][1], x[3][2]);
      r.a_W = Vec3(x[4][0], x[4][1], x[4][2]);
      r.dw_B = Vec3(x[5][0], x[5][1], x[5][2]);
      last_ = r;
      return r;
    } catch (const std::exception& e) {
      error_->message = "trajectory: evaluate(" + std::to_string(t) + ") " + e.what();
      error_->failed = true;
      return last_;
    }
  }

 private:
  std::unique_ptr<GilObject> evaluate_;
  std::shared_ptr<PythonTrajectoryError> error_;
  mutable ObjectReference last_;  // the update runs on one thread at a time
};

// settings.custom_trajectory for trajectory(position, quaternion) -> evaluate, called with the
// object's pose at reset.
ObjectTrajectoryFactory PythonTrajectoryFactory(const py::object& trajectory,
                                                std::shared_ptr<PythonTrajectoryError> error) {
  if (!PyCallable_Check(trajectory.ptr())) {
    throw py::type_error("trajectory must be a callable trajectory(position, quaternion) -> evaluate");
  }
  auto factory = std::make_shared<GilObject>(trajectory);
  return [factory, error](const RigidTransform& X_WO0) -> std::unique_ptr<ObjectTrajectory> {
    py::gil_scoped_acquire gil;
    const Eigen::Quaterniond q(X_WO0.linear());
    const double wxyz[4] = {q.w(), q.x(), q.y(), q.z()};
    const Vec3 p = X_WO0.translation();
    py::object evaluate = factory->object(py::array_t<double>(3, p.data()), py::array_t<double>(4, wxyz));
    if (!PyCallable_Check(evaluate.ptr())) {
      throw py::type_error("trajectory(position, quaternion) must return a callable evaluate(t)");
    }
    error->failed = false;  // a new trajectory, a new start
    error->message.clear();
    return std::make_unique<PythonTrajectory>(std::move(evaluate), error, X_WO0);
  };
}

// A controller bound to the Python model whose mjModel it reads (kept alive with it).
struct PyController {
  py::object model;
  std::unique_ptr<HandController> controller;
  std::shared_ptr<PythonTrajectoryError> trajectory_error;  // with a Python trajectory

  PyController(py::object model_, const std::string& model_path, const py::object& object, const py::object& delay,
               const py::object& worker, const py::object& waypoints, const py::object& trajectory)
      : model(std::move(model_)) {
    const mjModel* m = ModelOf(model, "model");
    if (!HasControllerConfig(m, model_path)) {
      throw py::value_error((model_path.empty() ? std::string("model") : model_path) + ": no <custom><text name=\"" +
                            kControllerElement + "\"> element configures the controller");
    }
    ControllerSettings settings = ReadControllerSettings(m, model_path);
    if (!object.is_none()) settings.object = object.cast<std::string>();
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
    if (!trajectory.is_none()) {
      if (!waypoints.is_none()) throw py::value_error("give waypoints or trajectory, not both");
      // The trajectory is evaluated on the calling thread only (ControlUpdate::BeginReference), so
      // the worker never runs Python: an update left running when control returns to Python never
      // waits for the GIL.
      trajectory_error = std::make_shared<PythonTrajectoryError>();
      settings.custom_trajectory = PythonTrajectoryFactory(trajectory, trajectory_error);
    }
    controller = std::make_unique<HandController>(m, settings, model_path);
  }
  // Raises the Python trajectory's error, if it raised one.
  void CheckTrajectory() const {
    if (trajectory_error && trajectory_error->failed) throw std::runtime_error(trajectory_error->message);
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
  out["warm_start_order"] = s.warm_start_order;
  out["basis"] = s.basis == InternalBasis::kOrthonormal ? "orthonormal" : "banded";
  out["delay"] = s.delay == CommandDelay::kNone ? "none" : "period";
  out["worker"] = s.worker;
  out["start"] = s.trajectory.start;
  out["duration"] = s.trajectory.duration;
  out["translation"] = std::vector<double>(s.trajectory.translation_W.data(), s.trajectory.translation_W.data() + 3);
  out["axis"] = std::vector<double>(s.trajectory.axis_B.data(), s.trajectory.axis_B.data() + 3);
  out["angle_deg"] = s.trajectory.angle * 180.0 / M_PI;
  py::array_t<double> rows({static_cast<py::ssize_t>(s.waypoints.size()), py::ssize_t{7}});
  auto r = rows.mutable_unchecked<2>();
  for (size_t k = 0; k < s.waypoints.size(); ++k) {
    const Waypoint& w = s.waypoints[k];
    const Vec3 r_deg = w.r_O0O * (180.0 / M_PI);
    const double row[7] = {w.t, w.p_O0O_W.x(), w.p_O0O_W.y(), w.p_O0O_W.z(), r_deg.x(), r_deg.y(), r_deg.z()};
    for (int i = 0; i < 7; ++i) r(k, i) = row[i];
  }
  out["waypoints"] = rows;
  out["max_position_error"] = s.verdict.max_position_error;
  out["max_orientation_error_deg"] = s.verdict.max_orientation_error * 180.0 / M_PI;
  out["allow_separation"] = s.verdict.allow_separation;
  out["allow_slip"] = s.verdict.allow_slip;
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
    ok = controller.step(data, 1000)  # 1000 physics steps in closed loop; False: diverged

The first step (or update) attaches the controller to data: the reference starts at data's object
pose. It does so again whenever data's time has gone back (mujoco.mj_resetData, a keyframe).

object names the object in place of the element's (a model of several hands: one controller per
hand, each for its own object; the hand is the moving bodies that chains of biomorph contacts join
to the object, bodies_left_out names the others). delay and worker override the element's values ('none' | 'period'; worker: use a background
thread, with delay='period' for the update's distribution beside the physics, with delay='none'
for the rest of its reference beside its factorisation; the same numbers either way). waypoints, an (n, 7) array of rows t, x, y, z, rx, ry, rz (s; displacement
from the start position, world axes, m; rotation vector from the start orientation, body axes,
deg: the waypoints key's convention), replaces the element's reference: the trajectory runs in
C++, so it costs nothing per step. trajectory, a trajectory of your own, replaces it too:

    def circle(position, quaternion):   # the object's pose at reset (m, w x y z)
        def evaluate(t):                 # t: simulated time (s)
            return position_W, quaternion_wxyz, v_W, w_B, a_W, dw_B
        return evaluate                  # (3,), (4,), (3,) x 4: v_W, a_W world, w_B, dw_B body axes

evaluate runs in every control update (twice with delay='period') on the calling thread, holding
the GIL: a Python call per update (~10 us each here, against ~60 us for the update), and no other
Python thread runs meanwhile; the worker thread runs no Python and is used as with the element's
reference; an exception in it stops step and is raised as RuntimeError. Several controllers (one per MjData) may run at once, in threads: step
releases the GIL.
)doc")
      .def(py::init<py::object, const std::string&, const py::object&, const py::object&, const py::object&,
                    const py::object&, const py::object&>(),
           py::arg("model"), py::kw_only(), py::arg("model_path") = "", py::arg("object") = py::none(),
           py::arg("delay") = py::none(),
           py::arg("worker") = py::none(), py::arg("waypoints") = py::none(), py::arg("trajectory") = py::none(),
           "HandController(model, *, model_path='', object=None, delay=None, worker=None, waypoints=None, "
           "trajectory=None); "
           "model_path names the file in errors (and is the folder of a relative pose_file)")
      .def("reset",
           [](PyController& c, const py::handle& d) { c.controller->Reset(c.data(d)); }, py::arg("data"),
           "start the reference at data's object pose (call mujoco.mj_forward first) and schedule the first update "
           "(step, update and update_now do it by themselves on first use and when data's time went back)")
      .def("step",
           [](PyController& c, const py::handle& d, long nstep) {
             if (nstep < 0) throw py::value_error("nstep must be >= 0, not " + std::to_string(nstep));
             mjData* data = c.data(d);
             const mjModel* model = c.m();
             bool ok = true;
             {
               py::gil_scoped_release release;
               const PythonTrajectoryError* error = c.trajectory_error.get();
               for (long i = 0; i < nstep && !(error && error->failed); ++i) {
                 if (!c.controller->Step(model, data)) {
                   ok = false;
                   break;
                 }
               }
             }
             c.CheckTrajectory();
             return ok;
           },
           py::arg("data"), py::arg("nstep") = 1,
           "nstep physics steps in closed loop: mujoco.mj_step1, the control update when due, mujoco.mj_step2. "
           "Returns False (and stops) when the state diverged: MuJoCo then reset data, and the controller "
           "steps no more until reset(). A Python trajectory's error stops them and is raised.")
      .def("update",
           [](PyController& c, const py::handle& d) {
             mjData* data = c.data(d);
             const mjModel* model = c.m();
             bool updated = false;
             {
               py::gil_scoped_release release;
               updated = c.controller->Update(model, data);
             }
             c.CheckTrajectory();
             return updated;
           },
           py::arg("data"),
           "between mujoco.mj_step1 and mj_step2: run the update if due and write data.ctrl; True if it ran")
      .def("update_now",
           [](PyController& c, const py::handle& d) {
             mjData* data = c.data(d);
             const mjModel* model = c.m();
             {
               py::gil_scoped_release release;
               c.controller->UpdateNow(model, data);
             }
             c.CheckTrajectory();
           },
           py::arg("data"), "run an update now (after mujoco.mj_forward) and write data.ctrl")
      .def(
          "commanded_forces",
          [](const PyController& c, const py::handle& d) {
            // What `biomorph analyze --preload` prints: fbar* of the last update, per contact in the
            // plugin's preload-key order and per tendon.
            const mjData* data = c.data(d);
            const ControlUpdate& update = c.controller->update();
            const ContactJacobian& jac = update.contact_jacobian();
            const Eigen::VectorXd& fbar = update.commanded();
            const Plant& plant = c.controller->plant();
            py::dict contacts, tendons;
            if (fbar.size() != jac.rows() + plant.num_tendons()) {
              throw py::value_error("commanded_forces: no control update has run (call update_now first)");
            }
            for (int j = 0; j < plant.num_contacts(); ++j) {
              const double* first = fbar.data() + jac.row_offset(j);
              contacts[py::str(plant.contact(data, j).name())] = std::vector<double>(first, first + jac.row_count(j));
            }
            for (int h = 0; h < plant.num_tendons(); ++h) {
              tendons[py::str(plant.tendon(data, h).name())] = fbar(jac.rows() + h);
            }
            py::dict out;
            out["contacts"] = contacts;
            out["tendons"] = tendons;
            return out;
          },
          py::arg("data"),
          "{'contacts': {name: [components]}, 'tendons': {name: t}}: the last update's commanded forces fbar* "
          "(N, N m; contact components in the preload key's order), as `biomorph analyze --preload` prints them")
      .def_property_readonly("report", [](const PyController& c) { return c.controller->report(); },
                             "the last update's ControlReport (a copy)")
      .def_property_readonly("settings", [](const PyController& c) { return SettingsDict(c.controller->settings()); },
                             "the biomorph:controller settings in use (dict)")
      .def_property_readonly("latency", [](const PyController& c) { return c.controller->latency(); },
                             "command delay (s): 0, or 1/rate with delay='period'")
      .def_property_readonly("object_body", [](const PyController& c) { return c.controller->update().object_body(); },
                             "body id of the manipulated object")
      .def_property_readonly("dofs", [](const PyController& c) { return c.controller->update().columns(); },
                             "the hand's dofs (ascending; the object's among them): the columns of its contact "
                             "Jacobian, every dof when the model is one hand and its object")
      .def_property_readonly("bodies_left_out",
                             [](const PyController& c) { return c.controller->update().bodies_left_out(); },
                             "the moving bodies that are not this controller's hand, as a sentence's subject "
                             "('body \"h1_palm\" and 9 other moving bodies are'), '' when there are none");

  m.def(
      "step_hands",
      [](const py::handle& d, const py::sequence& hands, long nstep) {
        if (nstep < 0) throw py::value_error("nstep must be >= 0, not " + std::to_string(nstep));
        if (py::len(hands) == 0) throw py::value_error("step_hands: give at least one HandController");
        std::vector<PyController*> controllers;
        for (const py::handle& hand : hands) {
          if (!py::isinstance<PyController>(hand)) {
            throw py::type_error("step_hands: controllers must be biomorph.HandController, not " +
                                 std::string(py::str(py::type::of(hand).attr("__name__"))));
          }
          controllers.push_back(&hand.cast<PyController&>());
          if (!controllers.back()->model.is(controllers.front()->model)) {
            throw py::value_error("step_hands: every controller must be made on the same model");
          }
        }
        mjData* data = controllers.front()->data(d);
        const mjModel* model = controllers.front()->m();
        std::vector<HandController*> raw;
        for (PyController* c : controllers) raw.push_back(c->controller.get());
        auto failed = [&] {
          for (const PyController* c : controllers) {
            if (c->trajectory_error && c->trajectory_error->failed) return true;
          }
          return false;
        };
        bool ok = true;
        {
          py::gil_scoped_release release;
          for (long i = 0; i < nstep && !failed(); ++i) {
            if (!StepHands(model, data, raw)) {
              ok = false;
              break;
            }
          }
        }
        for (const PyController* c : controllers) c->CheckTrajectory();
        return ok;
      },
      py::arg("data"), py::arg("controllers"), py::arg("nstep") = 1,
      "nstep physics steps of a model of several hands, each with its HandController (one per object): "
      "mujoco.mj_step1, every controller's update in order, mujoco.mj_step2. Returns False (and stops) when the "
      "state diverged: MuJoCo then reset data, and every controller steps no more until reset(). Releases the GIL.");
}

}  // namespace biomorph::python
