#include "features/geometry/essential_pose.h"

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>
#include <vector>

#include "features/geometry/relative_pose_refinement.h"
#include "features/geometry/usac_params.h"

namespace vantage {
namespace {

// recoverPose drops points farther than this many baselines as "at
// infinity"; COLMAP's cheirality test uses the same bound.
constexpr double kMaxDepthInBaselines = 1000;

// Scale of the Cauchy loss of the pose refinement, in pixels: residuals
// well inside the inlier threshold count fully, borderline ones less.
constexpr double kLossScalePx = 1.0;

Eigen::Matrix3d ToEigen(const cv::Mat& m) {
  Eigen::Matrix3d out;
  cv::cv2eigen(m, out);
  return out;
}

// Median angle, in degrees, between the two viewing rays of each inlier,
// from the points recoverPose triangulated in the first camera's frame.
double MedianTriangulationAngleDeg(const cv::Mat& points4d, const cv::Mat& mask,
                                   const Eigen::Vector3d& center2) {
  std::vector<double> angles;
  for (int i = 0; i < points4d.cols; ++i) {
    if (mask.at<uchar>(i) == 0) continue;
    const double w = points4d.at<double>(3, i);
    if (w == 0) {
      angles.push_back(0);  // at infinity: parallel rays
      continue;
    }
    const Eigen::Vector3d x(points4d.at<double>(0, i) / w,
                            points4d.at<double>(1, i) / w,
                            points4d.at<double>(2, i) / w);
    const Eigen::Vector3d ray1 = x, ray2 = x - center2;
    const double denom = ray1.norm() * ray2.norm();
    const double cos_angle =
        denom > 0 ? std::clamp(ray1.dot(ray2) / denom, -1.0, 1.0) : 1.0;
    angles.push_back(std::acos(cos_angle) * 180.0 / M_PI);
  }
  if (angles.empty()) return 0;
  auto middle = angles.begin() + angles.size() / 2;
  std::nth_element(angles.begin(), middle, angles.end());
  return *middle;
}

std::vector<Eigen::Vector2d> Rows(const cv::Mat& points, const cv::Mat& mask) {
  std::vector<Eigen::Vector2d> out;
  for (int i = 0; i < points.rows; ++i) {
    if (mask.at<uchar>(i) != 0) {
      out.emplace_back(points.at<double>(i, 0), points.at<double>(i, 1));
    }
  }
  return out;
}

}  // namespace

cv::Mat EstimateEssentialPose(const cv::Mat& scaled1, const cv::Mat& scaled2,
                              const cv::Mat& normalized1,
                              const cv::Mat& normalized2, double focal,
                              const VerificationOptions& options,
                              TwoViewGeometry* geometry) {
  const cv::Matx33d k(focal, 0, 0, 0, focal, 0, 0, 0, 1);
  const cv::Mat identity = cv::Mat::eye(3, 3, CV_64F);
  cv::Mat mask;
  const cv::Mat e = cv::findEssentialMat(
      scaled1, scaled2, k, k, cv::noArray(), cv::noArray(), mask,
      MakeUsacParams(options, UsacModel::kEssential));
  if (e.rows != 3 || e.cols != 3) return cv::Mat();
  cv::Mat r, t;
  if (cv::recoverPose(e, normalized1, normalized2, identity, r, t,
                      kMaxDepthInBaselines, mask) < 5) {
    return cv::Mat();
  }
  Eigen::Matrix3d R = ToEigen(r);
  Eigen::Vector3d translation;
  cv::cv2eigen(t, translation);
  const double threshold = options.max_error_px / focal;
  RefineRelativePose(Rows(normalized1, mask), Rows(normalized2, mask),
                     kLossScalePx / focal, &R, &translation,
                     &geometry->rotation_std_deg);

  const Eigen::Matrix3d refined = EssentialFromPose(R, translation);
  for (int i = 0; i < normalized1.rows; ++i) {
    const Eigen::Vector2d x1(normalized1.at<double>(i, 0),
                             normalized1.at<double>(i, 1));
    const Eigen::Vector2d x2(normalized2.at<double>(i, 0),
                             normalized2.at<double>(i, 1));
    mask.at<uchar>(i) = SampsonDistance(refined, x1, x2) <= threshold;
  }
  cv::Mat refined_cv, points4d;
  cv::eigen2cv(refined, refined_cv);
  geometry->num_inliers_E =
      cv::recoverPose(refined_cv, normalized1, normalized2, identity, r, t,
                      kMaxDepthInBaselines, mask, points4d);
  geometry->E = refined;
  geometry->R = ToEigen(r);
  cv::cv2eigen(t, geometry->t);
  geometry->t.normalize();
  geometry->triangulation_angle_deg = MedianTriangulationAngleDeg(
      points4d, mask, -geometry->R.transpose() * geometry->t);
  return mask;
}

}  // namespace vantage
