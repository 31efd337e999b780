// biomorph._biomorph: the C++ side of the biomorph Python package. Importing it loads
// libbiomorph_plugin, whose load registers biomorph.contact and biomorph.tendon with the libmujoco
// of the `mujoco` package (the same library: both name libmujoco.so.<version>).
#include <string>

#include <mujoco/mujoco.h>
#include <pybind11/pybind11.h>

#include "plugin/mujoco/config.h"
#include "plugin/mujoco/register.h"
#include "python/src/bindings.h"
#include "python/src/mujoco_objects.h"

namespace py = pybind11;

PYBIND11_MODULE(_biomorph, m) {
  m.doc() = "biomorph's engine plugins and hand controller on mujoco.MjModel / mujoco.MjData";
  biomorph::python::InitTypes();
  // Configuration errors (a bad controller element, a model the controller cannot drive).
  py::register_exception<biomorph::ConfigError>(m, "ConfigError", PyExc_ValueError);
  m.attr("MUJOCO_VERSION") = biomorph::BuiltMujocoVersionString();  // the headers it was built with
  m.def("plugins_registered", &biomorph::PluginsRegistered,
        "True if biomorph.contact and biomorph.tendon are registered with the running libmujoco");
  m.def("_live_instances", &biomorph::internal::LiveInstances,
        "plugin instances alive in this process (one per contact and tendon per MjData)");
  biomorph::python::BindPlant(m);
  biomorph::python::BindController(m);
  biomorph::python::BindSurfaces(m);
}
