// The parts of the `vantage` Python module, one file each, put together by
// vantage_module.cc.
#pragma once

#include <pybind11/pybind11.h>

namespace vantage::python {

void RegisterReconstruct(pybind11::module_& m);     // reconstruct()
void RegisterReconstruction(pybind11::module_& m);  // Reconstruction
void RegisterBundleAdjust(pybind11::module_& m);    // bundle_adjust()
void RegisterInspect(pybind11::module_& m);         // inspect()

}  // namespace vantage::python
