#include "tests/support/strecha_data.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <mutex>
#include <stdexcept>

#include "features/extraction/parallel_extraction.h"

namespace vantage {
namespace testing_data {
namespace {

std::vector<double> ReadNumbers(const std::string& path, size_t count) {
  std::ifstream in(path);
  std::vector<double> values;
  double v;
  while (values.size() < count && in >> v) values.push_back(v);
  if (values.size() != count) {
    throw std::runtime_error(path + ": expected " + std::to_string(count) +
                             " numbers");
  }
  return values;
}

std::string ImageName(int image) {
  char name[16];
  std::snprintf(name, sizeof(name), "%04d.jpg", image);
  return name;
}

}  // namespace

std::string StrechaDir(const std::string& set) {
  return std::string(VANTAGE_SHARED_DATASETS) + "/strecha/" + set;
}

bool HaveStrecha(const std::string& set) {
  return std::filesystem::exists(StrechaDir(set) + "/K.txt");
}

Camera StrechaCamera(const std::string& set) {
  const std::vector<double> k = ReadNumbers(StrechaDir(set) + "/K.txt", 9);
  Camera camera;
  camera.camera_id = 1;
  camera.model = CameraModelId::kPinhole;
  camera.width = 3072;
  camera.height = 2048;
  camera.params = {k[0], k[4], k[2], k[5]};
  return camera;
}

GroundTruthPose StrechaPose(const std::string& set, int image) {
  // K (9), distortion (3), R camera->world (9), C (3).
  const std::vector<double> v =
      ReadNumbers(StrechaDir(set) + "/gt/" + ImageName(image) + ".camera", 24);
  GroundTruthPose pose;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) pose.R_cam_to_world(r, c) = v[12 + 3 * r + c];
  }
  pose.center = Eigen::Vector3d(v[21], v[22], v[23]);
  return pose;
}

void GroundTruthRelativePose(const GroundTruthPose& pose1,
                             const GroundTruthPose& pose2, Eigen::Matrix3d* R,
                             Eigen::Vector3d* t) {
  // x_i = R_i^T (X - C_i) and X = R_1 x_1 + C_1 give
  // x_2 = R_2^T R_1 x_1 + R_2^T (C_1 - C_2).
  *R = pose2.R_cam_to_world.transpose() * pose1.R_cam_to_world;
  *t = (pose2.R_cam_to_world.transpose() * (pose1.center - pose2.center))
           .normalized();
}

std::vector<const ImageFeatures*> StrechaFeatures(
    const std::string& set, const std::vector<int>& images, int max_image_size,
    int max_features) {
  static std::mutex mutex;
  static std::map<std::string, std::unique_ptr<ImageFeatures>> cache;
  std::lock_guard<std::mutex> lock(mutex);
  auto key = [&](int image) {
    return set + "/" + std::to_string(max_image_size) + "/" +
           std::to_string(max_features) + "/" + std::to_string(image);
  };
  std::vector<std::string> paths;
  std::vector<int> missing;
  for (int image : images) {
    if (cache.count(key(image)) ||
        std::find(missing.begin(), missing.end(), image) != missing.end()) {
      continue;
    }
    missing.push_back(image);
    paths.push_back(StrechaDir(set) + "/images/" + ImageName(image));
  }
  SiftOptions options;
  options.max_image_size = max_image_size;
  options.max_features = max_features;
  ExtractImagesInParallel(
      paths, options, 2, [&](size_t index, ExtractionResult result) {
        if (!result.ok()) throw std::runtime_error(result.error);
        cache[key(missing[index])] =
            std::make_unique<ImageFeatures>(std::move(result.features));
      });
  std::vector<const ImageFeatures*> out;
  for (int image : images) out.push_back(cache.at(key(image)).get());
  return out;
}

double RotationAngleDeg(const Eigen::Matrix3d& R) {
  return Eigen::AngleAxisd(R).angle() * 180.0 / M_PI;
}

double AngleBetweenDeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  // atan2 of |a x b| and a.b stays accurate for tiny angles.
  return std::atan2(a.cross(b).norm(), a.dot(b)) * 180.0 / M_PI;
}

}  // namespace testing_data
}  // namespace vantage
