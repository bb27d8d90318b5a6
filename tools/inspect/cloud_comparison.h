// Cloud-to-cloud distances between PATH's cloud and OTHER's, in both
// directions (each point of one to the nearest point of the other), after
// an optional similarity that brings PATH into OTHER's frame.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>

#include "io/ply/ply_io.h"
#include "pipeline/model/reconstruction.h"

namespace vantage {

enum class CloudAlignment {
  kNone,     // compare the coordinates as they are
  kCameras,  // Umeyama similarity of the camera centres, matched by image
             // name (datasets/evaluation.h); both must be reconstructions
};

// "none" | "cameras"; throws InputError naming the option otherwise.
CloudAlignment ParseCloudAlignment(const std::string& name);
const char* CloudAlignmentName(CloudAlignment alignment);

struct DistanceSummary {
  size_t points = 0;  // distances measured (one per source point)
  double mean = 0, median = 0, p90 = 0, max = 0;
};

struct CameraAlignment {
  size_t matched_images = 0;  // registered in both, by name
  double scale = 1;
  Eigen::Matrix4d similarity = Eigen::Matrix4d::Identity();  // PATH -> OTHER
  // Pose differences after the alignment, in OTHER's units and degrees.
  double median_position = 0, max_position = 0;
  double median_rotation_deg = 0, max_rotation_deg = 0;
};

struct CloudComparison {
  CloudAlignment alignment = CloudAlignment::kNone;
  std::optional<CameraAlignment> cameras;  // set for kCameras
  DistanceSummary path_to_other;           // in OTHER's units
  DistanceSummary other_to_path;
};

// `path_model` and `other_model` may be null (bare clouds). Throws
// InputError when the alignment cannot be made: kCameras without two
// reconstructions, or with fewer than 3 images in common.
CloudComparison CompareClouds(const PointCloud& path_cloud,
                              const Reconstruction* path_model,
                              const PointCloud& other_cloud,
                              const Reconstruction* other_model,
                              CloudAlignment alignment, int threads);

}  // namespace vantage
