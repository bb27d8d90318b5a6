#include "tools/python/python_errors.h"

#include <exception>
#include <string>

#include "pipeline/base/error.h"

namespace py = pybind11;

namespace vantage::python {
namespace {

// Owned by the module, which is never unloaded once imported.
PyObject* error_class = nullptr;
PyObject* input_error_class = nullptr;
PyObject* reconstruction_failure_class = nullptr;
PyObject* io_error_class = nullptr;

PyObject* AddClass(py::module_& m, const char* name, const char* doc,
                   PyObject* base, int exit_code) {
  const std::string qualified = std::string("vantage.") + name;
  PyObject* cls =
      PyErr_NewExceptionWithDoc(qualified.c_str(), doc, base, nullptr);
  if (cls == nullptr) throw py::error_already_set();
  if (exit_code > 0) py::handle(cls).attr("exit_code") = exit_code;
  m.add_object(name, py::handle(cls));  // takes a reference of its own
  return cls;
}

}  // namespace

void RegisterErrors(py::module_& m) {
  error_class = AddClass(m, "Error",
                         "A failure of Vantage's that is not a bug: the "
                         "message names the file and the problem.",
                         PyExc_Exception, /*exit_code=*/0);
  input_error_class =
      AddClass(m, "InputError", "A bad file or option (the CLI's exit code 2).",
               error_class, 2);
  reconstruction_failure_class = AddClass(
      m, "ReconstructionFailure",
      "Valid input, but no model could be made (exit code 3).", error_class, 3);
  io_error_class = AddClass(
      m, "IoError",
      "The system refused a read or write: disk full, permission (exit code "
      "4).",
      error_class, 4);
  py::register_exception_translator([](std::exception_ptr thrown) {
    try {
      if (thrown) std::rethrow_exception(thrown);
    } catch (const InputError& e) {
      PyErr_SetString(input_error_class, e.what());
    } catch (const ReconstructionFailure& e) {
      PyErr_SetString(reconstruction_failure_class, e.what());
    } catch (const IoError& e) {
      PyErr_SetString(io_error_class, e.what());
    }
  });
}

}  // namespace vantage::python
