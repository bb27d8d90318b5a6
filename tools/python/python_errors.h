// Our three kinds of failure (pipeline/base/error.h) as Python exceptions:
// vantage.Error, and under it vantage.InputError, ReconstructionFailure
// and IoError, each with the one-line message the CLI prints and the CLI's
// exit code as `exit_code` (README "Errors and exit codes").
#pragma once

#include <pybind11/pybind11.h>

namespace vantage::python {

// Adds the exception classes to `m` and translates our C++ errors into
// them wherever a binding lets one through.
void RegisterErrors(pybind11::module_& m);

}  // namespace vantage::python
