// vantage.bundle_adjust(problem, **solver_options): what `vantage ba
// PROBLEM` runs (ba/bundle_adjustment.h), on a BAL file or on a
// vantage.Reconstruction in place, returning the document `vantage ba
// --json` prints (tools/cli/ba_report.h) as a dict: the same options, the
// same parsing, the same numbers.
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <filesystem>
#include <optional>
#include <string>

#include "ba/bundle_adjustment.h"
#include "io/models/bal_io.h"
#include "pipeline/base/error.h"
#include "pipeline/base/stopwatch.h"
#include "tools/cli/ba_report.h"
#include "tools/python/bindings.h"
#include "tools/python/json_to_python.h"

namespace py = pybind11;

namespace vantage::python {
namespace {

GaugeFixing ParseGauge(const std::string& name) {
  if (name == "none") return GaugeFixing::kNone;
  if (name == "first-image-and-scale") return GaugeFixing::kFirstImageAndScale;
  if (name == "first-image") return GaugeFixing::kFirstImage;
  throw InputError(
      "gauge: expected none, first-image or first-image-and-scale, got '" +
      name + "'");
}

}  // namespace

void RegisterBundleAdjust(py::module_& m) {
  const BundleAdjustmentOptions defaults;
  m.def(
      "bundle_adjust",
      [](const py::object& problem, const std::string& backend,
         const std::string& solver, const std::string& loss, double loss_scale,
         const std::string& refine_intrinsics, int threads, int max_iterations,
         double function_tolerance, double gradient_tolerance,
         double parameter_tolerance, bool covariance, bool progress,
         const std::string& gauge,
         const std::optional<std::filesystem::path>& output) {
        BundleAdjustmentOptions options;
        options.backend = ParseBaBackend(backend);
        options.linear_solver = ParseLinearSolver(solver);
        options.loss = ParseLossType(loss);
        options.refine_intrinsics =
            ParseIntrinsicsRefinement(refine_intrinsics);
        options.loss_scale = loss_scale;
        options.num_threads = threads;
        options.max_iterations = max_iterations;
        options.function_tolerance = function_tolerance;
        options.gradient_tolerance = gradient_tolerance;
        options.parameter_tolerance = parameter_tolerance;
        options.compute_covariance = covariance;
        options.print_progress = progress;
        if (const std::string why = options.Check(); !why.empty()) {
          throw InputError(why);
        }
        BundleAdjustmentConfig config;
        config.gauge = ParseGauge(gauge);

        // A Reconstruction is adjusted in place; a path is read as BAL.
        std::optional<Reconstruction> loaded;
        Reconstruction* model = nullptr;
        std::string path;
        if (py::isinstance<Reconstruction>(problem)) {
          model = problem.cast<Reconstruction*>();
        } else {
          path = py::module_::import("os")
                     .attr("fspath")(problem)
                     .cast<std::string>();
        }
        double load_seconds = 0;
        BundleAdjustmentSummary summary;
        {
          py::gil_scoped_release release;
          if (model == nullptr) {
            const Stopwatch load_time;
            loaded = ReadBal(path);
            load_seconds = load_time.Seconds();
            model = &*loaded;
          }
          summary = AdjustBundle(config, options, model);
          if (output) WriteBal(*model, output->string());
        }
        if (!summary.usable) {
          throw ReconstructionFailure((path.empty()
                                           ? std::string("bundle adjustment")
                                           : path + ": bundle adjustment") +
                                      " failed: " + summary.termination);
        }
        // What `vantage ba --json` adds to the summary.
        nlohmann::json j = cli::BaSummaryToJson(summary);
        j["problem"] = path.empty() ? nlohmann::json() : nlohmann::json(path);
        j["loss"] = loss;
        j["loss_scale_px"] = loss_scale;
        j["threads"] = threads;
        j["max_iterations"] = max_iterations;
        j["time"]["load_s"] = load_seconds;
        j["gauge"] = gauge;
        return JsonToPython(j);
      },
      py::arg("problem"), py::kw_only(), py::arg("backend") = "native",
      py::arg("solver") = "auto", py::arg("loss") = "huber",
      py::arg("loss_scale") = defaults.loss_scale,
      py::arg("refine_intrinsics") = "all",
      py::arg("threads") = defaults.num_threads,
      py::arg("max_iterations") = defaults.max_iterations,
      py::arg("function_tolerance") = defaults.function_tolerance,
      py::arg("gradient_tolerance") = defaults.gradient_tolerance,
      py::arg("parameter_tolerance") = defaults.parameter_tolerance,
      py::arg("covariance") = false, py::arg("progress") = false,
      py::arg("gauge") = "none", py::arg("output") = py::none(),
      R"(Bundle adjustment of a BAL problem file (plain text or .bz2) or of a
vantage.Reconstruction (refined in place), as `vantage ba` runs it.

Options as the CLI's (`vantage ba --help`): backend (native, ceres),
solver (auto, dense-schur, sparse-schur, iterative-schur,
sparse-cholesky), loss (huber, cauchy, none), loss_scale (px),
refine_intrinsics (none, focal, focal-distortion, all), threads,
max_iterations, function_tolerance, gradient_tolerance,
parameter_tolerance, covariance (per-image pose standard deviations),
progress (print every iteration to stdout), gauge (none as `vantage ba`,
first-image, first-image-and-scale), output (write the solved problem as
BAL).

Returns the dict `vantage ba --json` prints: initial_cost, final_cost
(Ceres' cost: half the sum of robustified squared residuals),
initial_rms_px, final_rms_px, iterations, successful_iterations,
termination, linear_solver, backend, num_cameras, num_points,
num_observations, time, cost_trace, and diagnosis (one dict per symptom
of README "What breaks, and how to tell": symptom, present, value,
threshold, measured, and likely_cause and fix when present); with
covariance, sigma2_px2 and pose_uncertainty. Raises vantage.InputError for
a bad file or option and vantage.ReconstructionFailure when no usable
solution was found.)");
}

}  // namespace vantage::python
