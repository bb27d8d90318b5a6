#include "pipeline/sfm/absolute_pose.h"

#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>

#include "pipeline/sfm/seeded_opencv_rng.h"

namespace vantage {

std::string AbsolutePoseOptions::Check() const {
  if (!(max_error_px > 0)) return "registration: max error must be positive";
  if (min_inliers < 4) return "registration: min inliers must be at least 4";
  if (!(min_inlier_ratio >= 0 && min_inlier_ratio <= 1)) {
    return "registration: min inlier ratio must be in [0, 1]";
  }
  if (max_iterations < 1) return "registration: max iterations must be >= 1";
  return "";
}

AbsolutePoseResult EstimateAbsolutePose(
    const Camera& camera, const std::vector<Eigen::Vector2d>& pixels,
    const std::vector<Eigen::Vector3d>& points,
    const AbsolutePoseOptions& options) {
  AbsolutePoseResult result;
  const size_t n = pixels.size();
  if (n < static_cast<size_t>(options.min_inliers)) {
    result.failure = "only " + std::to_string(n) +
                     " 2D-3D correspondences (need " +
                     std::to_string(options.min_inliers) + ")";
    return result;
  }
  std::vector<cv::Point2d> image_points(n);
  std::vector<cv::Point3d> object_points(n);
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d uv =
        PixelToNormalized(camera.model, camera.params.data(), pixels[i]);
    image_points[i] = {uv.x(), uv.y()};
    object_points[i] = {points[i].x(), points[i].y(), points[i].z()};
  }
  // The threshold in normalised units: pixels over the mean focal length.
  const double focal = MeanFocalLength(camera.model, camera.params.data());

  cv::UsacParams usac;
  usac.threshold = options.max_error_px / focal;
  usac.confidence = options.confidence;
  usac.maxIterations = options.max_iterations;
  usac.randomGeneratorState = options.seed;
  usac.isParallel = false;  // determinism
  usac.sampler = cv::SAMPLING_UNIFORM;
  usac.score = cv::SCORE_METHOD_MSAC;
  usac.loMethod = cv::LOCAL_OPTIM_INNER_LO;
  cv::Mat k = cv::Mat::eye(3, 3, CV_64F);
  cv::Mat rvec, tvec, inliers;
  bool ok = false;
  try {
    const internal::SeededOpenCvRng rng(options.seed);
    ok = cv::solvePnPRansac(object_points, image_points, k, cv::noArray(), rvec,
                            tvec, inliers, usac);
  } catch (const cv::Exception& e) {
    result.failure = std::string("PnP failed: ") + e.err;
    return result;
  }
  if (!ok || inliers.empty()) {
    result.failure = "PnP RANSAC found no pose";
    return result;
  }
  for (int r = 0; r < inliers.rows * inliers.cols; ++r) {
    result.inliers.push_back(static_cast<size_t>(inliers.at<int>(r)));
  }
  const double ratio = static_cast<double>(result.inliers.size()) / n;
  if (static_cast<int>(result.inliers.size()) < options.min_inliers ||
      ratio < options.min_inlier_ratio) {
    result.failure = "PnP found " + std::to_string(result.inliers.size()) +
                     " inliers of " + std::to_string(n) + " correspondences";
    return result;
  }
  for (int i = 0; i < 3; ++i) {
    result.pose.params[i] = rvec.at<double>(i);
    result.pose.params[3 + i] = tvec.at<double>(i);
  }
  result.success = true;
  return result;
}

}  // namespace vantage
