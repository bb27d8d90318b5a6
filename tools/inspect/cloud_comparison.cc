#include "tools/inspect/cloud_comparison.h"

#include <Eigen/Geometry>
#include <map>

#include "datasets/evaluation.h"
#include "pipeline/base/error.h"
#include "pipeline/base/median.h"
#include "tools/inspect/histogram_builder.h"
#include "tools/inspect/neighbour_search.h"

namespace vantage {
namespace {

DistanceSummary Summarise(const std::vector<float>& distances) {
  DistanceSummary s;
  s.points = distances.size();
  if (distances.empty()) return s;
  std::vector<double> d(distances.begin(), distances.end());
  double sum = 0;
  for (double v : d) {
    sum += v;
    s.max = std::max(s.max, v);
  }
  s.mean = sum / d.size();
  s.median = Median(d);
  s.p90 = Quantile(std::move(d), 0.9);
  return s;
}

// OTHER's cameras play the part of the ground truth that EvaluatePoses
// aligns PATH's cameras onto.
CameraAlignment AlignCameras(const Reconstruction& path_model,
                             const Reconstruction& other_model) {
  std::map<std::string, GroundTruthPose> target;
  for (const auto& [name, pose] : RegisteredPosesByName(other_model)) {
    target[name] = {pose.Rotation(), pose.Center()};
  }
  const std::optional<PoseEvaluation> e =
      EvaluatePoses(RegisteredPosesByName(path_model), target);
  if (!e) {
    throw InputError(
        "--align cameras: fewer than 3 registered images with the same name "
        "in both models; use --align none");
  }
  CameraAlignment a;
  a.matched_images = e->images.size();
  a.scale = e->scale;
  a.similarity = e->similarity;
  a.median_position = e->median_position;
  a.max_position = e->max_position;
  a.median_rotation_deg = e->median_rotation_deg;
  a.max_rotation_deg = e->max_rotation_deg;
  return a;
}

}  // namespace

CloudAlignment ParseCloudAlignment(const std::string& name) {
  if (name == "none") return CloudAlignment::kNone;
  if (name == "cameras") return CloudAlignment::kCameras;
  throw InputError("--align: unknown alignment '" + name +
                   "' (expected none or cameras)");
}

const char* CloudAlignmentName(CloudAlignment alignment) {
  return alignment == CloudAlignment::kCameras ? "cameras" : "none";
}

CloudComparison CompareClouds(const PointCloud& path_cloud,
                              const Reconstruction* path_model,
                              const PointCloud& other_cloud,
                              const Reconstruction* other_model,
                              CloudAlignment alignment, int threads) {
  CloudComparison out;
  out.alignment = alignment;
  std::vector<Eigen::Vector3f> moved = path_cloud.xyz;
  if (alignment == CloudAlignment::kCameras) {
    if (path_model == nullptr || other_model == nullptr) {
      throw InputError(
          "--align cameras needs two reconstructions (folders with cameras); "
          "bare clouds have no cameras to align by: use --align none");
    }
    out.cameras = AlignCameras(*path_model, *other_model);
    const Eigen::Matrix4d& sim = out.cameras->similarity;
    for (Eigen::Vector3f& p : moved) {
      p = (sim * p.cast<double>().homogeneous()).head<3>().cast<float>();
    }
  } else if (path_cloud.offset != other_cloud.offset) {
    // Double-precision clouds are held relative to their own offsets: put
    // PATH's points relative to OTHER's.
    const Eigen::Vector3d shift = path_cloud.offset - other_cloud.offset;
    for (Eigen::Vector3f& p : moved) {
      p = (p.cast<double>() + shift).cast<float>();
    }
  }
  const NeighbourIndex other_index(other_cloud.xyz);
  out.path_to_other = Summarise(other_index.NearestDistances(moved, threads));
  const NeighbourIndex path_index(moved);
  out.other_to_path =
      Summarise(path_index.NearestDistances(other_cloud.xyz, threads));
  return out;
}

}  // namespace vantage
