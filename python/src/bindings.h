// The parts of the biomorph._biomorph extension module (module.cc puts them together).
#pragma once

#include <pybind11/pybind11.h>

namespace biomorph::python {

void BindPlant(pybind11::module_& m);
void BindController(pybind11::module_& m);
void BindSurfaces(pybind11::module_& m);

}  // namespace biomorph::python
