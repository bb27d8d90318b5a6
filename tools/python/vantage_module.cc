// `import vantage`: the library's front end for Python, beside the CLI
// (README "Python"). Each part is in its own *_binding.cc.
#include <pybind11/pybind11.h>

#include "tools/python/bindings.h"
#include "tools/python/python_errors.h"

namespace py = pybind11;

PYBIND11_MODULE(vantage, m) {
  m.doc() =
      "Vantage structure from motion: reconstruct(), Reconstruction, "
      "bundle_adjust(), inspect(); failures raise vantage.Error.";
  m.attr("__version__") = VANTAGE_VERSION;
  vantage::python::RegisterErrors(m);
  vantage::python::RegisterReconstruction(m);
  vantage::python::RegisterReconstruct(m);
  vantage::python::RegisterBundleAdjust(m);
  vantage::python::RegisterInspect(m);
}
