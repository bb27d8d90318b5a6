// vantage.reconstruct(images, out, progress=None, **options): what
// `vantage reconstruct IMAGES -o OUT` runs (pipeline/stages/
// reconstruct_stage.h), with the CLI's option names in Python spelling and
// the same parsing (tools/cli/option_parsing.h, pair_selection_options.h).
// The GIL is released while the pipeline works; its log lines come back
// through a LineSinkBuffer and reach Python with the GIL held.
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <filesystem>
#include <iomanip>
#include <optional>
#include <ostream>
#include <sstream>
#include <string>
#include <utility>

#include "io/ply/ply_io.h"
#include "pipeline/base/error.h"
#include "pipeline/base/parallel_for.h"
#include "pipeline/stages/reconstruct_stage.h"
#include "tools/cli/option_parsing.h"
#include "tools/cli/pair_selection_options.h"
#include "tools/python/bindings.h"
#include "tools/python/progress_lines.h"
#include "tools/render/scene_render.h"

namespace py = pybind11;

namespace vantage::python {
namespace {

// The CLI's parsers name their option ("--matcher: expected ..."); a Python
// caller passed a keyword ("matcher: expected ...").
std::string KeywordMessage(const std::string& message) {
  if (message.rfind("--", 0) != 0) return message;
  const size_t end = message.find(':');
  if (end == std::string::npos) return message;
  std::string name = message.substr(2, end - 2);
  for (char& c : name) c = c == '-' ? '_' : c;
  return name + message.substr(end);
}

template <typename Parse>
auto WithKeywordNames(const Parse& parse) {
  try {
    return parse();
  } catch (const InputError& e) {
    throw InputError(KeywordMessage(e.what()));
  }
}

// intrinsics=: "fx,fy,cx,cy" as on the command line, or four numbers.
std::array<double, 4> IntrinsicsArgument(const py::object& value) {
  std::string text;
  if (py::isinstance<py::str>(value)) {
    text = value.cast<std::string>();
  } else {
    std::ostringstream joined;
    joined << std::setprecision(17);
    const char* separator = "";
    for (const py::handle item : value) {
      joined << separator << item.cast<double>();
      separator = ",";
    }
    text = joined.str();
  }
  return WithKeywordNames([&] { return cli::ParseIntrinsics(text); });
}

// Where the pipeline's log goes: each line to `progress` as a dict, or,
// with no callback, to Python's sys.stderr (so that Jupyter and pytest see
// it). An exception the callback raises stops further calls and is raised
// again when the run returns: the pipeline has no point to stop at midway.
class PythonLog {
 public:
  explicit PythonLog(py::object progress)
      : progress_(std::move(progress)),
        buffer_([this](const std::string& line) { Deliver(line); }),
        stream_(&buffer_) {}

  std::ostream& stream() { return stream_; }

  // With the GIL held, after the run.
  void Finish() {
    buffer_.FlushPartialLine();
    if (error_) throw *error_;
  }

 private:
  void Deliver(const std::string& text) {
    py::gil_scoped_acquire gil;
    if (error_) return;
    try {
      if (progress_.is_none()) {
        py::module_::import("sys").attr("stderr").attr("write")(text + "\n");
        return;
      }
      const ProgressLine line = ParseProgressLine(text);
      py::dict event;
      event["stage"] = line.stage;
      event["done"] = line.done ? py::object(py::int_(*line.done)) : py::none();
      event["total"] =
          line.total ? py::object(py::int_(*line.total)) : py::none();
      event["unit"] = line.unit;
      event["line"] = line.line;
      progress_(event);
    } catch (py::error_already_set& e) {
      error_.emplace(std::move(e));
    }
  }

  py::object progress_;
  std::optional<py::error_already_set> error_;
  LineSinkBuffer buffer_;
  std::ostream stream_;
};

py::dict SummaryDict(const ReconstructSummary& s) {
  py::dict d;
  d["registered"] = s.registered;
  d["total_images"] = s.total_images;
  d["points"] = s.points;
  d["num_models"] = s.num_models;
  d["mean_reprojection_px"] = s.mean_reprojection_px;
  d["output_dir"] = s.output_dir;
  d["points_ply"] = s.points_ply;
  d["report"] = s.output_dir + "/report.json";
  return d;
}

}  // namespace

void RegisterReconstruct(py::module_& m) {
  const ReconstructOptions defaults;
  m.def(
      "reconstruct",
      [](const std::filesystem::path& images, const std::filesystem::path& out,
         py::object progress,
         const std::optional<std::filesystem::path>& workspace,
         const py::object& intrinsics,
         const std::optional<std::string>& camera_model, bool single_camera,
         const std::optional<std::string>& refine_intrinsics,
         const std::string& matcher, int overlap, int retrieval_k,
         const std::string& retrieval_descriptor, int max_features,
         int max_image_size, const std::string& mapper, double loss_scale,
         int threads, uint64_t seed, bool overwrite, bool ply_with_cameras,
         bool preview, bool quiet) {
        ReconstructOptions o;
        o.image_dir = images.string();
        o.output_dir = out.string();
        if (workspace) o.workspace = workspace->string();
        if (!intrinsics.is_none()) {
          o.features.camera.intrinsics = IntrinsicsArgument(intrinsics);
          o.features.camera.model = CameraModelId::kPinhole;
        }
        if (camera_model) {
          o.features.camera.model = WithKeywordNames(
              [&] { return cli::ParseImageCameraModel(*camera_model); });
        }
        o.features.camera.single_camera = single_camera;
        if (refine_intrinsics) {
          // Asked for explicitly: applies to known intrinsics too.
          o.mapper.refine_unknown = WithKeywordNames(
              [&] { return ParseIntrinsicsRefinement(*refine_intrinsics); });
          o.mapper.refine_known = o.mapper.refine_unknown;
        }
        cli::PairSelectionArgs pairs;
        pairs.matcher = matcher;
        pairs.descriptor = retrieval_descriptor;
        WithKeywordNames([&] {
          cli::ApplyPairSelectionArgs(pairs, &o.matching);
          return 0;
        });
        o.matching.overlap = overlap;
        if (retrieval_k < 1) throw InputError("retrieval_k: must be positive");
        o.matching.retrieval.k = retrieval_k;
        o.features.sift.max_features = max_features;
        o.features.sift.max_image_size = max_image_size;
        const std::optional<MapperChoice> choice = ParseMapperChoice(mapper);
        if (!choice) {
          throw InputError(
              "mapper: expected auto, incremental, global or clustered, got "
              "'" +
              mapper + "'");
        }
        o.mapper_choice = *choice;
        if (!(loss_scale > 0)) throw InputError("loss_scale: must be positive");
        o.mapper.loss_scale_px = loss_scale;
        if (threads > 0) {
          o.features.num_threads = threads;
          o.matching.num_threads = threads;
        }
        o.mapper.ba_threads = ThreadsFor(threads, SIZE_MAX);
        o.global_mapper.threads = o.mapper.ba_threads;
        if (seed > (1u << 30)) {
          throw InputError("seed: must be between 0 and 2^30");
        }
        o.matching.verification.seed = seed;
        o.mapper.seed = static_cast<int>(seed);
        o.overwrite = overwrite;
        o.ply_with_cameras = ply_with_cameras;
        o.progress = quiet ? ProgressMode::kQuiet : ProgressMode::kLines;
        if (preview) {
          // The CLI's preview.png: one front view, the subject filling it.
          o.write_extra_outputs = [](const Reconstruction& model,
                                     const std::string& dir) {
            RenderOptions render;
            render.view = RenderView::kFront;
            WriteRenderPng(CloudFromReconstruction(model), &model, render,
                           dir + "/preview.png");
          };
        }
        PythonLog log(std::move(progress));
        ReconstructSummary summary;
        {
          py::gil_scoped_release release;
          summary = RunReconstruction(o, log.stream());
        }
        log.Finish();
        return SummaryDict(summary);
      },
      py::arg("images"), py::arg("out"), py::arg("progress") = py::none(),
      py::kw_only(), py::arg("workspace") = py::none(),
      py::arg("intrinsics") = py::none(), py::arg("camera_model") = py::none(),
      py::arg("single_camera") = false,
      py::arg("refine_intrinsics") = py::none(), py::arg("matcher") = "auto",
      py::arg("overlap") = defaults.matching.overlap,
      py::arg("retrieval_k") = defaults.matching.retrieval.k,
      py::arg("retrieval_descriptor") = "vlad",
      py::arg("max_features") = defaults.features.sift.max_features,
      py::arg("max_image_size") = defaults.features.sift.max_image_size,
      py::arg("mapper") = "auto",
      py::arg("loss_scale") = defaults.mapper.loss_scale_px,
      py::arg("threads") = 0, py::arg("seed") = 0, py::arg("overwrite") = false,
      py::arg("ply_with_cameras") = false, py::arg("preview") = true,
      py::arg("quiet") = false,
      R"(Photos (a folder, or a video file) to camera poses and a coloured
sparse point cloud in the new folder `out`, as `vantage reconstruct IMAGES
-o OUT` writes it (points.ply, cameras.ply, sparse/, models/N/, report.json,
preview.png); the workspace (features, matches) is OUT.workspace unless
`workspace` is given, and is reused by a second run.

progress: None (the log lines go to sys.stderr) or a callable taking one
dict {stage, done, total, unit, line}: done/total are ints on a counted
progress line ("features: 3 / 11 images, ...") and None on a note or a
warning. It is called with the GIL held, from the pipeline's threads one
call at a time. An exception it raises stops further calls and is raised
when the run returns.

Options as the CLI's (`vantage reconstruct --help`): intrinsics
("fx,fy,cx,cy" or four numbers: PINHOLE, held fixed), camera_model
(PINHOLE, SIMPLE_RADIAL, RADIAL), single_camera, refine_intrinsics
(none, focal, focal-distortion, all), matcher (auto, exhaustive,
sequential, retrieval), overlap, retrieval_k, retrieval_descriptor (vlad,
bow), max_features, max_image_size, mapper (auto, incremental, global,
clustered), loss_scale (px), threads (0: all cores), seed, overwrite,
ply_with_cameras, preview (write preview.png), quiet (only warnings).

Returns {registered, total_images, points, num_models,
mean_reprojection_px, output_dir, points_ply, report}. Raises
vantage.InputError (bad folder or option), vantage.ReconstructionFailure
(no model) or vantage.IoError; none leaves an output folder behind.)");
}

}  // namespace vantage::python
