// vantage.inspect(path, ...): the statistics `vantage inspect PATH --json`
// prints (tools/inspect), as a dict.
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <filesystem>
#include <optional>
#include <string>

#include "pipeline/base/error.h"
#include "pipeline/base/stopwatch.h"
#include "tools/inspect/inspect_report.h"
#include "tools/python/bindings.h"
#include "tools/python/json_to_python.h"

namespace py = pybind11;

namespace vantage::python {

void RegisterInspect(py::module_& m) {
  const CloudStatisticsOptions defaults;
  m.def(
      "inspect",
      [](const std::filesystem::path& path,
         const std::optional<std::filesystem::path>& compare,
         const std::string& align, int threads, int outlier_k,
         double outlier_std) {
        CloudStatisticsOptions cloud_options;
        cloud_options.threads = threads;
        cloud_options.outlier_k = outlier_k;
        cloud_options.outlier_std_ratio = outlier_std;
        if (const std::string why = cloud_options.Check(); !why.empty()) {
          throw InputError(why);
        }
        if (align != "auto") ParseCloudAlignment(align);  // before loading
        nlohmann::json json;
        {
          py::gil_scoped_release release;
          const Stopwatch start;
          const InspectInput input = LoadInspectInput(path.string());
          std::optional<InspectInput> other;
          if (compare) other = LoadInspectInput(compare->string());
          const double load_seconds = start.Seconds();
          // --align auto: cameras when both are reconstructions.
          CloudAlignment alignment = CloudAlignment::kNone;
          if (other) {
            alignment = align != "auto" ? ParseCloudAlignment(align)
                        : input.IsReconstruction() && other->IsReconstruction()
                            ? CloudAlignment::kCameras
                            : CloudAlignment::kNone;
          }
          InspectReport report = BuildInspectReport(
              input, other ? &*other : nullptr, alignment, cloud_options,
              ReconstructionStatisticsOptions());
          report.load_seconds = load_seconds;
          report.seconds = start.Seconds();
          json = InspectReportToJson(report);
        }
        return JsonToPython(json);
      },
      py::arg("path"), py::kw_only(), py::arg("compare") = py::none(),
      py::arg("align") = "auto", py::arg("threads") = defaults.threads,
      py::arg("outlier_k") = defaults.outlier_k,
      py::arg("outlier_std") = defaults.outlier_std_ratio,
      R"(Statistics of a point cloud (PLY) or of a reconstruction (a
reconstruct output folder or a COLMAP text model), optionally compared with
another (compare=, align= none or cameras; auto: cameras when both are
reconstructions): the dict `vantage inspect PATH --json` prints.)");
}

}  // namespace vantage::python
