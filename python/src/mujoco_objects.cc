#include "python/src/mujoco_objects.h"

#include <pybind11/stl.h>

namespace biomorph::python {
namespace {

MujocoTypes* types = nullptr;

std::uintptr_t AddressOf(const py::handle& object) {
  return object.attr("_address").cast<std::uintptr_t>();
}

std::string TypeName(const py::handle& object) {
  return py::str(py::type::handle_of(object).attr("__name__")).cast<std::string>();
}

}  // namespace

void InitTypes() {
  py::module_ mujoco = py::module_::import("mujoco");
  types = new MujocoTypes{mujoco.attr("MjModel"), mujoco.attr("MjData")};  // lives as long as the module
}

const MujocoTypes& Types() { return *types; }

const mjModel* ModelOf(const py::handle& model, const char* argument) {
  if (!py::isinstance(model, types->model_type)) {
    throw py::type_error(std::string(argument) + " must be a mujoco.MjModel, not " + TypeName(model));
  }
  return reinterpret_cast<const mjModel*>(AddressOf(model));
}

mjData* DataOf(const py::handle& data, const py::handle& model, const char* argument) {
  if (!py::isinstance(data, types->data_type)) {
    throw py::type_error(std::string(argument) + " must be a mujoco.MjData, not " + TypeName(data));
  }
  if (AddressOf(data.attr("model")) != AddressOf(model)) {
    throw py::value_error(std::string(argument) + " was made from another mujoco.MjModel than this object's");
  }
  return reinterpret_cast<mjData*>(AddressOf(data));
}

}  // namespace biomorph::python
