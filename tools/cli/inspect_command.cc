// `vantage inspect PATH`: statistics of a point cloud (PLY) or of a
// reconstruction folder, optionally compared with another, and pictures of
// it (tools/render). The work is in tools/inspect and tools/render.
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <string>

#include "pipeline/base/error.h"
#include "pipeline/base/stopwatch.h"
#include "tools/cli/commands.h"
#include "tools/inspect/inspect_report.h"
#include "tools/render/histogram_plot.h"
#include "tools/render/html_viewer.h"
#include "tools/render/scene_render.h"

namespace vantage::cli {
namespace {

namespace fs = std::filesystem;

struct InspectArgs {
  std::string path;
  bool json = false;
  std::string compare;
  std::string align = "auto";
  int threads = 2;
  int outlier_k = CloudStatisticsOptions().outlier_k;
  double outlier_std = CloudStatisticsOptions().outlier_std_ratio;
  std::string render;
  std::string view = "front";
  std::string size = "1600x1200";
  std::string plots;
  std::string html;
};

// "WxH" -> width, height; throws InputError naming the option.
std::pair<int, int> ParseSize(const std::string& text) {
  int width = 0, height = 0;
  char x = 0, extra = 0;
  if (std::sscanf(text.c_str(), "%d%c%d%c", &width, &x, &height, &extra) != 3 ||
      (x != 'x' && x != 'X') || width < 16 || height < 16 || width > 16384 ||
      height > 16384) {
    throw InputError(
        "--size: expected WIDTHxHEIGHT between 16 and 16384, got '" + text +
        "'");
  }
  return {width, height};
}

CloudAlignment ChooseAlignment(const InspectArgs& args,
                               const InspectInput& input,
                               const InspectInput& other) {
  if (args.align != "auto") return ParseCloudAlignment(args.align);
  return input.IsReconstruction() && other.IsReconstruction()
             ? CloudAlignment::kCameras
             : CloudAlignment::kNone;
}

// Notes go to stderr under --json, so that stdout stays one JSON document.
std::ostream& Notes(const InspectArgs& args) {
  return args.json ? std::cerr : std::cout;
}

void WritePictures(const InspectArgs& args, const InspectInput& input,
                   const InspectReport& report) {
  const Reconstruction* model = input.model ? &*input.model : nullptr;
  if (!args.render.empty()) {
    RenderOptions options;
    options.view = ParseRenderView(args.view);
    std::tie(options.width, options.height) = ParseSize(args.size);
    WriteRenderPng(input.cloud, model, options, args.render);
    Notes(args) << "wrote " << args.render << "\n";
  }
  if (!args.plots.empty()) {
    std::error_code ec;
    fs::create_directories(args.plots, ec);
    if (ec) throw IoError(args.plots + ": cannot create: " + ec.message());
    std::vector<std::pair<std::string, const Histogram*>> plots = {
        {"point_spacing.png", &report.cloud.spacing_histogram},
        {"density.png", &report.cloud.density_histogram}};
    if (report.model) {
      plots.push_back({"track_length.png", &report.model->track_length});
      plots.push_back(
          {"reprojection_error.png", &report.model->reprojection_error});
    }
    for (const auto& [name, histogram] : plots) {
      if (histogram->counts.empty()) continue;  // a one-point cloud
      WriteHistogramPng(*histogram, (fs::path(args.plots) / name).string());
    }
    Notes(args) << "wrote " << plots.size() << " histograms into " << args.plots
                << "\n";
  }
  if (!args.html.empty()) {
    HtmlViewerOptions options;
    options.title = fs::path(args.path).filename().string();
    const HtmlViewerResult result =
        WriteHtmlViewer(input.cloud, model, args.html, options);
    Notes(args) << "wrote " << args.html;
    if (result.points_shown < result.points_total) {
      Notes(args) << " (" << result.points_shown << " of "
                  << result.points_total << " points shown)";
    }
    Notes(args) << "\n";
  }
}

void RunInspect(const InspectArgs& args) {
  // Options are checked before the (possibly long) loading.
  if (!args.render.empty()) {
    ParseRenderView(args.view);
    ParseSize(args.size);
  }
  if (args.align != "auto") ParseCloudAlignment(args.align);
  CloudStatisticsOptions cloud_options;
  cloud_options.threads = args.threads;
  cloud_options.outlier_k = args.outlier_k;
  cloud_options.outlier_std_ratio = args.outlier_std;

  const Stopwatch start;
  const InspectInput input = LoadInspectInput(args.path);
  std::optional<InspectInput> other;
  if (!args.compare.empty()) other = LoadInspectInput(args.compare);
  const double load_seconds = start.Seconds();
  InspectReport report = BuildInspectReport(
      input, other ? &*other : nullptr,
      other ? ChooseAlignment(args, input, *other) : CloudAlignment::kNone,
      cloud_options, ReconstructionStatisticsOptions());
  report.load_seconds = load_seconds;
  report.seconds = start.Seconds();
  if (args.json) {
    std::cout << InspectReportToJson(report).dump(2) << "\n";
  } else {
    PrintInspectReport(report, std::cout);
  }
  std::cout.flush();
  WritePictures(args, input, report);
}

}  // namespace

void RegisterInspectCommand(CLI::App& app) {
  auto args = std::make_shared<InspectArgs>();
  CLI::App* cmd = app.add_subcommand(
      "inspect",
      "Statistics and pictures of a point cloud (PLY) or a reconstruction");
  cmd->add_option("PATH", args->path,
                  "A PLY file (ours, COLMAP's, MeshLab's, CloudCompare's), a "
                  "reconstruct output folder, or a COLMAP text model folder")
      ->required();
  cmd->add_flag("--json", args->json, "Print everything as JSON instead");
  cmd->add_option("--compare", args->compare,
                  "Another cloud or reconstruction: distances between the two "
                  "clouds, both directions");
  cmd->add_option("--align", args->align,
                  "none|cameras: bring PATH into OTHER's frame by a "
                  "similarity of the cameras matched by name (default: "
                  "cameras when both are reconstructions, else none)")
      ->check(CLI::IsMember({"auto", "none", "cameras"}));
  cmd->add_option("--threads", args->threads, "Threads for k-d tree queries")
      ->check(CLI::Range(1, 256));
  cmd->add_option("--outlier-k", args->outlier_k,
                  "Neighbours whose mean distance scores a point as outlier")
      ->check(CLI::Range(1, 1000));
  cmd->add_option("--outlier-std", args->outlier_std,
                  "Outlier if the score exceeds mean + this many std")
      ->check(CLI::Range(0.0, 100.0));
  cmd->add_option("--render", args->render,
                  "Write a picture of the cloud (and cameras) as PNG");
  cmd->add_option("--view", args->view, "top|front|side|orbit (--render)");
  cmd->add_option("--size", args->size, "WIDTHxHEIGHT of --render, px");
  cmd->add_option("--plots", args->plots,
                  "Write histograms (spacing, density, track length, "
                  "reprojection error) as PNG into this folder");
  cmd->add_option("--html", args->html,
                  "Write a self-contained 3D viewer as one HTML file");
  cmd->callback([args] { RunInspect(*args); });
}

}  // namespace vantage::cli
