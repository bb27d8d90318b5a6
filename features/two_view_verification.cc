// Two-view verification with OpenCV's USAC estimators.
//
// Calibrated pairs: keypoints are undistorted and normalised with
// PixelToNormalized, then scaled by one common focal length f (the mean of
// both cameras') and given to OpenCV with K = diag(f, f, 1). OpenCV divides
// the pixel threshold by f, i.e. it works in normalised units exactly as if
// we had passed normalised points and max_error_px / f; the scaling only
// keeps USAC's pixel-sized neighbourhood grid (graph-cut LO) meaningful.
//
// Determinism: with cv::UsacParams, every USAC random generator is built
// from UsacParams::randomGeneratorState (not cv::theRNG()), and
// isParallel = false keeps the search on the calling thread, so the result
// depends only on the inputs and the seed.
#include "features/two_view_verification.h"

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>
#include <stdexcept>

#include "features/essential_pose.h"
#include "features/usac_params.h"
#include "pipeline/model/camera_model.h"
#include "pipeline/model/error.h"

namespace vantage {
namespace {

// Angle between the two cameras' optical axes, for x2 = R x1 + t: camera
// 1's axis seen from camera 2 is R e_z.
double ViewingAngleDeg(const Eigen::Matrix3d& R) {
  return std::acos(std::clamp(R(2, 2), -1.0, 1.0)) * 180.0 / M_PI;
}

double MeanFocal(const Camera& camera) {
  return MeanFocalLength(camera.model, camera.params.data());
}

void CheckCamera(const Camera& camera) {
  if (static_cast<int>(camera.params.size()) !=
      ModelInfo(camera.model).num_params) {
    throw std::invalid_argument("VerifyPair: camera " +
                                std::to_string(camera.camera_id) +
                                " has the wrong number of parameters");
  }
}

Eigen::Matrix3d ToEigen(const cv::Mat& m) {
  Eigen::Matrix3d out;
  cv::cv2eigen(m, out);
  return out;
}

// Matches whose mask entry is set, in the input order.
std::vector<FeatureMatch> Select(const std::vector<FeatureMatch>& matches,
                                 const cv::Mat& mask) {
  std::vector<FeatureMatch> out;
  if (mask.empty()) return out;
  for (size_t i = 0; i < matches.size(); ++i) {
    if (mask.at<uchar>(static_cast<int>(i)) != 0) out.push_back(matches[i]);
  }
  return out;
}

}  // namespace

std::string VerificationOptions::Check() const {
  if (min_inliers < 5) return "min_inliers must be >= 5 (the 5-point solver)";
  if (!(max_error_px > 0)) return "max_error_px must be > 0";
  if (!(confidence > 0 && confidence < 1)) {
    return "confidence must be in (0, 1)";
  }
  if (max_iterations < 1) return "max_iterations must be >= 1";
  if (!(planar_inlier_ratio > 0)) return "planar_inlier_ratio must be > 0";
  if (!(min_triangulation_angle_deg >= 0)) {
    return "min_triangulation_angle_deg must be >= 0";
  }
  if (!(max_rotation_std_deg > 0)) return "max_rotation_std_deg must be > 0";
  if (!(max_viewing_angle_deg > 0 && max_viewing_angle_deg <= 180)) {
    return "max_viewing_angle_deg must be in (0, 180]";
  }
  return "";
}

TwoViewGeometry VerifyPair(const std::vector<Keypoint>& keypoints1,
                           const std::vector<Keypoint>& keypoints2,
                           const std::vector<FeatureMatch>& matches,
                           const Camera* camera1, const Camera* camera2,
                           const VerificationOptions& options) {
  const std::string problem = options.Check();
  if (!problem.empty()) throw InputError("verification options: " + problem);
  for (const FeatureMatch& m : matches) {
    if (m.idx1 >= keypoints1.size() || m.idx2 >= keypoints2.size()) {
      throw std::invalid_argument("VerifyPair: match index out of range");
    }
  }
  const bool calibrated = camera1 != nullptr && camera2 != nullptr;
  if (calibrated) {
    CheckCamera(*camera1);
    CheckCamera(*camera2);
  }

  TwoViewGeometry geometry;
  geometry.type = TwoViewGeometryType::kDegenerate;
  if (static_cast<int>(matches.size()) < options.min_inliers) return geometry;

  // Pixels (uncalibrated) or normalised coordinates scaled by `focal`.
  const int n = static_cast<int>(matches.size());
  cv::Mat points1(n, 2, CV_64F), points2(n, 2, CV_64F);
  cv::Mat normalized1, normalized2;
  double focal = 1;
  for (int i = 0; i < n; ++i) {
    const Keypoint& k1 = keypoints1[matches[i].idx1];
    const Keypoint& k2 = keypoints2[matches[i].idx2];
    points1.at<double>(i, 0) = k1.x;
    points1.at<double>(i, 1) = k1.y;
    points2.at<double>(i, 0) = k2.x;
    points2.at<double>(i, 1) = k2.y;
  }
  if (calibrated) {
    focal = 0.5 * (MeanFocal(*camera1) + MeanFocal(*camera2));
    normalized1.create(n, 2, CV_64F);
    normalized2.create(n, 2, CV_64F);
    for (int i = 0; i < n; ++i) {
      const Eigen::Vector2d u1 = PixelToNormalized(
          camera1->model, camera1->params.data(),
          {points1.at<double>(i, 0), points1.at<double>(i, 1)});
      const Eigen::Vector2d u2 = PixelToNormalized(
          camera2->model, camera2->params.data(),
          {points2.at<double>(i, 0), points2.at<double>(i, 1)});
      normalized1.at<double>(i, 0) = u1.x();
      normalized1.at<double>(i, 1) = u1.y();
      normalized2.at<double>(i, 0) = u2.x();
      normalized2.at<double>(i, 1) = u2.y();
    }
    points1 = normalized1 * focal;
    points2 = normalized2 * focal;
  }

  cv::Mat model_mask;  // inliers of E (in front of both cameras) or F
  if (calibrated) {
    model_mask = EstimateEssentialPose(points1, points2, normalized1,
                                       normalized2, focal, options, &geometry);
  } else {
    const cv::Mat f = cv::findFundamentalMat(
        points1, points2, model_mask,
        MakeUsacParams(options, UsacModel::kFundamental));
    if (f.rows == 3 && f.cols == 3) {
      geometry.F = ToEigen(f);
      geometry.num_inliers_F = cv::countNonZero(model_mask);
    } else {
      model_mask.release();
    }
  }
  cv::Mat h_mask;
  const cv::Mat h =
      cv::findHomography(points1, points2, h_mask,
                         MakeUsacParams(options, UsacModel::kHomography));
  if (h.rows == 3 && h.cols == 3) {
    geometry.H = ToEigen(h);
    if (calibrated) {  // back from the scaled to the normalised frame
      const Eigen::Vector3d s(focal, focal, 1);
      geometry.H = s.cwiseInverse().asDiagonal() * geometry.H * s.asDiagonal();
    }
    geometry.num_inliers_H = cv::countNonZero(h_mask);
  } else {
    h_mask.release();
  }

  const int model_inliers =
      calibrated ? geometry.num_inliers_E : geometry.num_inliers_F;
  if (std::max(model_inliers, geometry.num_inliers_H) < options.min_inliers) {
    return geometry;  // kDegenerate, no inlier matches, no pose
  }
  geometry.has_relative_pose =
      calibrated && geometry.num_inliers_E >= options.min_inliers;
  if (geometry.num_inliers_H >= options.planar_inlier_ratio * model_inliers) {
    // A plane or a rotation explains the matches. Without intrinsics there
    // is no angle to tell them apart: call it planar.
    const bool panoramic =
        calibrated &&
        geometry.triangulation_angle_deg < options.min_triangulation_angle_deg;
    geometry.type = panoramic ? TwoViewGeometryType::kPanoramic
                              : TwoViewGeometryType::kPlanar;
    // As COLMAP: keep whichever model explains more matches.
    geometry.inlier_matches = Select(
        matches, geometry.num_inliers_H > model_inliers ? h_mask : model_mask);
  } else if (calibrated &&
             (!(geometry.rotation_std_deg <= options.max_rotation_std_deg) ||
              ViewingAngleDeg(geometry.R) > options.max_viewing_angle_deg)) {
    // Undetermined or biased relative pose: rejected, counts and std kept
    // to say why.
    geometry.type = TwoViewGeometryType::kDegenerate;
    geometry.has_relative_pose = false;
  } else {
    geometry.type = calibrated ? TwoViewGeometryType::kCalibrated
                               : TwoViewGeometryType::kUncalibrated;
    geometry.inlier_matches = Select(matches, model_mask);
  }
  return geometry;
}

}  // namespace vantage
