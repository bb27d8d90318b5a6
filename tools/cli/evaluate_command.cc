// `vantage evaluate MODEL_DIR --gt GT`: camera poses of a reconstruction
// (COLMAP text model) against ground truth (datasets/ground_truth.h), after
// a similarity alignment (datasets/evaluation.h).
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "datasets/evaluation.h"
#include "datasets/ground_truth.h"
#include "io/files/atomic_write.h"
#include "io/models/colmap_model.h"
#include "pipeline/base/error.h"
#include "tools/cli/commands.h"

namespace vantage::cli {
namespace {

namespace fs = std::filesystem;

struct EvaluateArgs {
  std::string model_dir;
  std::string ground_truth;
  std::string json;
  bool quiet = false;
};

// The folder holding cameras.txt: the argument itself, or the sparse/ (or
// COLMAP's sparse/0/) of a reconstruction output folder.
std::string FindModel(const std::string& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) {
    throw InputError(dir + ": not a folder");
  }
  const std::string model = FindColmapTextModel(dir);
  if (!model.empty()) return model;
  throw InputError(dir +
                   ": no COLMAP text model (cameras.txt, images.txt, "
                   "points3D.txt) in it, in sparse/ or in sparse/0/");
}

std::map<std::string, Pose> PosesByName(const Reconstruction& model,
                                        const std::string& dir) {
  std::map<std::string, Pose> poses;
  for (const auto& [id, image] : model.images()) {
    if (!image.registered) continue;
    if (!poses.emplace(image.name, image.pose).second) {
      throw InputError(dir + ": image name " + image.name +
                       " appears twice in the model");
    }
  }
  return poses;
}

double Percent(double value, double extent) {
  return extent > 0 ? 100.0 * value / extent : 0.0;
}

void PrintRow(const std::string& name, int width, double rotation_deg,
              double position, double percent) {
  std::printf("%-*s %14.4f %16.5f %12.3f\n", width, name.c_str(), rotation_deg,
              position, percent);
}

void PrintTable(const PoseEvaluation& e, size_t num_truth,
                const std::vector<std::string>& unknown,
                const std::string& model_dir) {
  int width = 6;  // "median"
  for (const ImagePoseError& image : e.images) {
    width = std::max(width, static_cast<int>(image.name.size()));
  }
  std::printf(
      "evaluate: %zu of %zu ground-truth images in %s, aligned by a "
      "similarity (scale %.6g)\n",
      e.images.size(), num_truth, model_dir.c_str(), e.scale);
  std::printf("%-*s %14s %16s %12s\n", width, "image", "rotation [deg]",
              "position [gt]", "[% extent]");
  for (const ImagePoseError& image : e.images) {
    PrintRow(image.name, width, image.rotation_deg, image.position,
             Percent(image.position, e.scene_extent));
  }
  PrintRow("median", width, e.median_rotation_deg, e.median_position,
           Percent(e.median_position, e.scene_extent));
  PrintRow("max", width, e.max_rotation_deg, e.max_position,
           Percent(e.max_position, e.scene_extent));
  std::printf(
      "scene extent (largest distance between true centres): %.6g gt "
      "units\n",
      e.scene_extent);
  if (!e.missing.empty()) {
    std::printf("missing from the model (%zu):", e.missing.size());
    for (const std::string& name : e.missing) std::printf(" %s", name.c_str());
    std::printf("\n");
  }
  if (!unknown.empty()) {
    std::printf("in the model but not in the ground truth (%zu):",
                unknown.size());
    for (const std::string& name : unknown) std::printf(" %s", name.c_str());
    std::printf("\n");
  }
}

nlohmann::json ToJson(const PoseEvaluation& e, size_t num_truth,
                      const std::vector<std::string>& unknown,
                      const std::string& model_dir,
                      const std::string& ground_truth) {
  nlohmann::json images = nlohmann::json::array();
  for (const ImagePoseError& image : e.images) {
    images.push_back(
        {{"name", image.name},
         {"rotation_deg", image.rotation_deg},
         {"position", image.position},
         {"position_percent", Percent(image.position, e.scene_extent)}});
  }
  return {
      {"model", model_dir},
      {"ground_truth", ground_truth},
      {"images", images},
      {"missing", e.missing},
      {"not_in_ground_truth", unknown},
      {"summary",
       {{"num_ground_truth", num_truth},
        {"num_evaluated", e.images.size()},
        {"num_missing", e.missing.size()},
        {"scale", e.scale},
        {"scene_extent", e.scene_extent},
        {"median_rotation_deg", e.median_rotation_deg},
        {"max_rotation_deg", e.max_rotation_deg},
        {"median_position", e.median_position},
        {"max_position", e.max_position},
        {"median_position_percent", Percent(e.median_position, e.scene_extent)},
        {"max_position_percent", Percent(e.max_position, e.scene_extent)}}}};
}

void RunEvaluate(const EvaluateArgs& args) {
  const std::string model_dir = FindModel(args.model_dir);
  const std::map<std::string, Pose> estimated =
      PosesByName(ReadColmapText(model_dir), model_dir);
  const std::map<std::string, GroundTruthPose> truth =
      GroundTruthPoses(ReadGroundTruth(args.ground_truth));
  const std::optional<PoseEvaluation> evaluation =
      EvaluatePoses(estimated, truth);
  if (!evaluation) {
    throw InputError(model_dir + ": fewer than 3 of its " +
                     std::to_string(estimated.size()) +
                     " images are in the ground truth " + args.ground_truth +
                     " (names must match); cannot align");
  }
  std::vector<std::string> unknown;
  for (const auto& [name, pose] : estimated) {
    if (!truth.count(name)) unknown.push_back(name);
  }
  if (!args.json.empty()) {
    WriteFileAtomically(args.json, ToJson(*evaluation, truth.size(), unknown,
                                          model_dir, args.ground_truth)
                                           .dump(2) +
                                       "\n");
  }
  if (!args.quiet) PrintTable(*evaluation, truth.size(), unknown, model_dir);
}

}  // namespace

void RegisterEvaluateCommand(CLI::App& app) {
  auto args = std::make_shared<EvaluateArgs>();
  CLI::App* cmd = app.add_subcommand(
      "evaluate", "Compare a model's camera poses with ground truth");
  cmd->add_option("MODEL_DIR", args->model_dir,
                  "Reconstruction output folder (with sparse/) or a folder "
                  "holding cameras.txt, images.txt, points3D.txt")
      ->required();
  cmd->add_option("--gt", args->ground_truth,
                  "Strecha gt/ folder of NAME.camera files, or a Middlebury "
                  "*_par.txt")
      ->required();
  cmd->add_option("--json", args->json,
                  "Also write per-image errors and the summary as JSON");
  cmd->add_flag("--quiet", args->quiet, "Print nothing (errors aside)");
  cmd->callback([args] { RunEvaluate(*args); });
}

}  // namespace vantage::cli
