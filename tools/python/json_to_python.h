// Our JSON reports (`vantage ba --json`, `vantage inspect --json`) as
// Python dicts, lists and numbers, so that a Python caller gets exactly the
// document the CLI prints, with no second list of fields to keep in step.
#pragma once

#include <pybind11/pybind11.h>
#include <nlohmann/json.hpp>

namespace vantage::python {

pybind11::object JsonToPython(const nlohmann::json& value);

}  // namespace vantage::python
