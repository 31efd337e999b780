// MuJoCo's Python objects (mujoco.MjModel, mujoco.MjData) as the C structs they wrap, without a
// copy: the bindings keep the Python object alive and use the struct's address, which the
// `mujoco` package publishes as `_address`. Type errors name what was passed.
#pragma once

#include <cstdint>
#include <string>

#include <mujoco/mujoco.h>
#include <pybind11/pybind11.h>

namespace biomorph::python {

namespace py = pybind11;

// The mujoco package's classes, looked up once when the module is imported.
struct MujocoTypes {
  py::object model_type;  // mujoco.MjModel
  py::object data_type;   // mujoco.MjData
};
const MujocoTypes& Types();
void InitTypes();

// The mjModel* of a mujoco.MjModel; TypeError for anything else.
const mjModel* ModelOf(const py::handle& model, const char* argument);
// The mjData* of a mujoco.MjData made from `model` (the same Python model or one with the same
// address); TypeError for anything else, ValueError for data of another model.
mjData* DataOf(const py::handle& data, const py::handle& model, const char* argument);

}  // namespace biomorph::python
