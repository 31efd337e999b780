// biomorph.Plant and biomorph.PlantMonitor: the plugin's contacts and tendons of a mujoco.MjData
// as numpy arrays (one row per contact or tendon, in the model's instance order).
#include "python/src/bindings.h"

#include <string>
#include <vector>

#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include "controller/mujoco/plant_monitor.h"
#include "plugin/mujoco/plant.h"
#include "python/src/mujoco_objects.h"

namespace biomorph::python {
namespace {

using Array = py::array_t<double>;
using BoolArray = py::array_t<bool>;

// A Plant bound to the Python model that owns its mjModel (kept alive with it).
struct PyPlant {
  py::object model;
  Plant plant;

  explicit PyPlant(py::object model_) : model(std::move(model_)), plant(ModelOf(model, "model")) {}
  const mjData* data(const py::handle& d) const { return DataOf(d, model, "data"); }

  // rows x cols array filled by fill(k, row pointer) for k < rows.
  template <typename Fill>
  Array Rows(int rows, std::vector<py::ssize_t> shape, Fill fill) const {
    Array out(shape);
    double* p = out.mutable_data();
    const py::ssize_t stride = rows > 0 ? out.size() / rows : 0;
    for (int k = 0; k < rows; ++k) fill(k, p + k * stride);
    return out;
  }
  // One value per tendon / one flag per contact, from a member function of the views.
  Array PerTendon(const py::handle& d, double (TendonView::*value)() const) const {
    const mjData* m_data = data(d);
    Array out(plant.num_tendons());
    for (int h = 0; h < plant.num_tendons(); ++h) out.mutable_at(h) = (plant.tendon(m_data, h).*value)();
    return out;
  }
  BoolArray PerContactFlag(const py::handle& d, bool (ContactView::*flag)() const) const {
    const mjData* m_data = data(d);
    BoolArray out(plant.num_contacts());
    for (int k = 0; k < plant.num_contacts(); ++k) out.mutable_at(k) = (plant.contact(m_data, k).*flag)();
    return out;
  }
  std::vector<std::string> contact_names() const {
    std::vector<std::string> names;
    for (int k = 0; k < plant.num_contacts(); ++k) names.push_back(ContactName(k));
    return names;
  }
  std::vector<std::string> tendon_names() const {
    std::vector<std::string> names;
    for (int h = 0; h < plant.num_tendons(); ++h) names.push_back(TendonName(h));
    return names;
  }
  // A name needs no mjData: the constants live in the model's plugin instance.
  std::string ContactName(int k) const {
    const mjModel* m = ModelOf(model, "model");
    return mj_id2name(m, mjOBJ_PLUGIN, plant.contact_instance(k));
  }
  std::string TendonName(int h) const {
    const mjModel* m = ModelOf(model, "model");
    return mj_id2name(m, mjOBJ_PLUGIN, plant.tendon_instance(h));
  }
};

int Index(int found, const std::string& kind, const std::string& name) {
  if (found < 0) throw py::key_error("no biomorph " + kind + " instance named '" + name + "'");
  return found;
}

struct PyMonitor {
  py::object model;
  PlantMonitor monitor;
  PyMonitor(py::object model_, const py::handle& data)
      : model(std::move(model_)), monitor(ModelOf(model, "model"), DataOf(data, model, "data")) {}
};

py::dict Worst(const WorstMargin& w) {
  py::dict out;
  out["value"] = w.value;
  out["where"] = w.where;
  out["time"] = w.time;
  return out;
}

// The margins of the last observation as arrays (N): contacts (normal, friction, module) and
// tendons (lower, upper).
py::dict Margins(const PlantMonitor& monitor) {
  const int nc = static_cast<int>(monitor.contacts().size());
  const int nt = static_cast<int>(monitor.tendons().size());
  Array normal(nc), friction(nc), module(nc), lower(nt), upper(nt);
  for (int k = 0; k < nc; ++k) {
    normal.mutable_at(k) = monitor.contacts()[k].normal;
    friction.mutable_at(k) = monitor.contacts()[k].friction;
    module.mutable_at(k) = monitor.contacts()[k].module;
  }
  for (int h = 0; h < nt; ++h) {
    lower.mutable_at(h) = monitor.tendons()[h].lower;
    upper.mutable_at(h) = monitor.tendons()[h].upper;
  }
  py::dict out;
  out["contact_normal"] = normal;
  out["contact_friction"] = friction;
  out["contact_module"] = module;
  out["tendon_lower"] = lower;
  out["tendon_upper"] = upper;
  return out;
}

}  // namespace

void BindPlant(py::module_& m) {
  py::class_<PyPlant>(m, "Plant", R"doc(
The biomorph.contact and biomorph.tendon instances of a model, read from an MjData without a copy.

Every query reads the values of the last evaluation of `data` (mujoco.mj_forward, or mj_step1:
after mujoco.mj_step they describe the state at the start of that step). Rows follow the model's
instance order (contact_names, tendon_names). Contact quantities are in the contact frame C
(origin at the contact point, z the normal out of geom1 towards geom2); forces act on geom2's
body (O), geom1's body (F) receives the opposite.
)doc")
      .def(py::init<py::object>(), py::arg("model"), "Plant(model: mujoco.MjModel)")
      .def_property_readonly("num_contacts", [](const PyPlant& p) { return p.plant.num_contacts(); })
      .def_property_readonly("num_tendons", [](const PyPlant& p) { return p.plant.num_tendons(); })
      .def_property_readonly("contact_names", &PyPlant::contact_names, "instance names of the contacts")
      .def_property_readonly("tendon_names", &PyPlant::tendon_names, "instance names of the tendons")
      .def("contact_index",
           [](const PyPlant& p, const std::string& name) { return Index(p.plant.ContactIndex(name), "contact", name); },
           py::arg("name"), "row of the contact instance `name` (KeyError if none)")
      .def("tendon_index",
           [](const PyPlant& p, const std::string& name) { return Index(p.plant.TendonIndex(name), "tendon", name); },
           py::arg("name"), "row of the tendon instance `name` (KeyError if none)")
      .def("contact_forces",
           [](const PyPlant& p, const py::handle& d) {
             const mjData* data = p.data(d);
             return p.Rows(p.plant.num_contacts(), {p.plant.num_contacts(), 6}, [&](int k, double* row) {
               const Vec6& f = p.plant.contact(data, k).force();
               for (int i = 0; i < 6; ++i) row[i] = f(i);
             });
           },
           py::arg("data"),
           "(num_contacts, 6): the spring wrench on O in the contact frame: f_tx, f_ty, p_n (N, compression "
           "positive), m_x, m_y, m_spin (N m)")
      .def("contact_deflections",
           [](const PyPlant& p, const py::handle& d) {
             const mjData* data = p.data(d);
             return p.Rows(p.plant.num_contacts(), {p.plant.num_contacts(), 6}, [&](int k, double* row) {
               const Vec6& x = p.plant.contact(data, k).deflection();
               for (int i = 0; i < 6; ++i) row[i] = x(i);
             });
           },
           py::arg("data"), "(num_contacts, 6): the spring deflection in the contact frame (m, m, m, rad, rad, rad)")
      .def("contact_coordinates",
           [](const PyPlant& p, const py::handle& d) {
             const mjData* data = p.data(d);
             return p.Rows(p.plant.num_contacts(), {p.plant.num_contacts(), 5}, [&](int k, double* row) {
               const auto eta = p.plant.contact(data, k).eta();
               for (int i = 0; i < 5; ++i) row[i] = eta(i);
             });
           },
           py::arg("data"),
           "(num_contacts, 5): the anchors' contact coordinates eta = (alpha_f (2), alpha_o (2), psi (rad)) in "
           "the charts contact_charts names (units of the chart: m or rad)")
      .def("contact_charts",
           [](const PyPlant& p, const py::handle& d) {
             const mjData* data = p.data(d);
             const int n = p.plant.num_contacts();
             py::array_t<int> out({static_cast<py::ssize_t>(n), static_cast<py::ssize_t>(2)});
             auto rows = out.mutable_unchecked<2>();
             for (int k = 0; k < n; ++k) {
               for (int side = 0; side < 2; ++side) rows(k, side) = p.plant.contact(data, k).chart(side);
             }
             return out;
           },
           py::arg("data"),
           "(num_contacts, 2) int: the chart of each surface's atlas (0: the surface's own, Surface.alternative_charts "
           "numbered from 1) that contact_coordinates' alpha1 and alpha2 are in")
      .def("contact_origins",
           [](const PyPlant& p, const py::handle& d) {
             const mjData* data = p.data(d);
             return p.Rows(p.plant.num_contacts(), {p.plant.num_contacts(), 3}, [&](int k, double* row) {
               const Vec3& o = p.plant.contact(data, k).origin();
               for (int i = 0; i < 3; ++i) row[i] = o(i);
             });
           },
           py::arg("data"), "(num_contacts, 3): the contact frame origins in the world frame (m)")
      .def("contact_rotations",
           [](const PyPlant& p, const py::handle& d) {
             const mjData* data = p.data(d);
             return p.Rows(p.plant.num_contacts(), {p.plant.num_contacts(), 3, 3}, [&](int k, double* row) {
               const Mat3& R = p.plant.contact(data, k).rotation();
               for (int i = 0; i < 3; ++i) {
                 for (int j = 0; j < 3; ++j) row[3 * i + j] = R(i, j);
               }
             });
           },
           py::arg("data"), "(num_contacts, 3, 3): R_WC, the contact frame axes (columns) in the world frame")
      .def("contact_frame_velocities",
           [](const PyPlant& p, const py::handle& d) {
             const mjData* data = p.data(d);
             return p.Rows(p.plant.num_contacts(), {p.plant.num_contacts(), 6}, [&](int k, double* row) {
               const ContactView c = p.plant.contact(data, k);
               for (int i = 0; i < 3; ++i) {
                 row[i] = c.origin_velocity()(i);
                 row[3 + i] = c.angular_velocity()(i);
               }
             });
           },
           py::arg("data"),
           "(num_contacts, 6): the contact frames' motion in the world frame, the origin's velocity (m/s) then "
           "the axes' angular velocity (rad/s), with the bodies and the anchors rolling at the contact "
           "coordinates' rates")
      .def("separated",
           [](const PyPlant& p, const py::handle& d) { return p.PerContactFlag(d, &ContactView::separated); },
           py::arg("data"), "(num_contacts,) bool: the unilateral contacts that have opened")
      .def("slipping",
           [](const PyPlant& p, const py::handle& d) { return p.PerContactFlag(d, &ContactView::slipping); },
           py::arg("data"), "(num_contacts,) bool: the contacts whose tangential force is at the friction limit")
      .def("contact_status",
           [](const PyPlant& p, const py::handle& d) {
             const mjData* data = p.data(d);
             std::vector<std::string> out;
             for (int k = 0; k < p.plant.num_contacts(); ++k) out.push_back(ToString(p.plant.contact(data, k).status()));
             return out;
           },
           py::arg("data"), "list of str: each contact's kinematic status ('ok', or why its rates are zero)")
      .def("tensions",
           [](const PyPlant& p, const py::handle& d) { return p.PerTendon(d, &TendonView::tension); },
           py::arg("data"), "(num_tendons,): tendon tensions (N, tension positive, zero when slack)")
      .def("tendon_lengths",
           [](const PyPlant& p, const py::handle& d) { return p.PerTendon(d, &TendonView::length); },
           py::arg("data"), "(num_tendons,): tendon path lengths (m)")
      .def("tendon_stretches",
           [](const PyPlant& p, const py::handle& d) { return p.PerTendon(d, &TendonView::stretch); },
           py::arg("data"), "(num_tendons,): stretch beyond the rest length, motor displacement included (m)")
      .def("potential_energy", [](const PyPlant& p, const py::handle& d) { return p.plant.PotentialEnergy(p.data(d)); },
           py::arg("data"), "the springs' and tendons' potential energy (J)")
      .def("margins",
           [](const PyPlant& p, const py::handle& d) {
             PlantMonitor monitor(ModelOf(p.model, "model"), p.data(d));
             monitor.Observe(ModelOf(p.model, "model"), p.data(d));
             return Margins(monitor);
           },
           py::arg("data"),
           "dict of arrays (N): contact_normal (p_n - f_min), contact_friction (mu p_n - |p_t|), contact_module "
           "(f_max - |p|), tendon_lower (t - t_min), tendon_upper (t_max - t); negative = bound violated")
      .def("reseat",
           [](const PyPlant& p, const py::handle& d) {
             ReseatContacts(ModelOf(p.model, "model"), DataOf(d, p.model, "data"));
           },
           py::arg("data"), "unseat every contact: the next evaluation seats the anchors at the present pose");

  py::class_<PyMonitor>(m, "PlantMonitor", R"doc(
Watches the plant's own forces (not the commanded ones) against the contact and tendon bounds over
a whole run: call observe(data) after each step; the worst margins and where they occurred.
)doc")
      .def(py::init<py::object, const py::handle&>(), py::arg("model"), py::arg("data"))
      .def("observe",
           [](PyMonitor& p, const py::handle& d) {
             p.monitor.Observe(ModelOf(p.model, "model"), DataOf(d, p.model, "data"));
           },
           py::arg("data"))
      .def_property_readonly("margins", [](const PyMonitor& p) { return Margins(p.monitor); },
                             "the margins of the last observation (as Plant.margins)")
      .def_property_readonly("worst_contact", [](const PyMonitor& p) { return Worst(p.monitor.worst_contact()); },
                             "dict(value (N), where, time (s)) over every observation")
      .def_property_readonly("worst_tendon", [](const PyMonitor& p) { return Worst(p.monitor.worst_tendon()); })
      .def_property_readonly("separations", [](const PyMonitor& p) { return p.monitor.separations(); },
                             "observations with a separated contact")
      .def_property_readonly("non_finite", [](const PyMonitor& p) { return p.monitor.non_finite(); },
                             "a NaN or inf was seen in qpos, qvel or a plugin force")
      .def_property_readonly("observations", [](const PyMonitor& p) { return p.monitor.observations(); });
}

}  // namespace biomorph::python
