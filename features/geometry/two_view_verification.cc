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
#include "features/geometry/two_view_verification.h"

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>
#include <stdexcept>

#include "features/geometry/chance_inliers.h"
#include "features/geometry/essential_pose.h"
#include "features/geometry/relative_pose_refinement.h"
#include "features/geometry/usac_params.h"
#include "pipeline/base/error.h"
#include "pipeline/model/camera_model.h"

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

struct Extent {
  double width = 0, height = 0;
};

// The image's size: the camera's, or without one the keypoints' extent
// (keypoints cover the image nearly edge to edge).
Extent ImageExtent(const Camera* camera, const std::vector<Keypoint>& keys) {
  if (camera != nullptr) return {double(camera->width), double(camera->height)};
  Extent e;
  for (const Keypoint& k : keys) {
    e.width = std::max(e.width, double(k.x));
    e.height = std::max(e.height, double(k.y));
  }
  return e;
}

// Normalised (undistorted) coordinates of pixel rows.
cv::Mat Normalize(const Camera& camera, const cv::Mat& pixels) {
  cv::Mat out(pixels.rows, 2, CV_64F);
  for (int i = 0; i < pixels.rows; ++i) {
    const Eigen::Vector2d u =
        PixelToNormalized(camera.model, camera.params.data(),
                          {pixels.at<double>(i, 0), pixels.at<double>(i, 1)});
    out.at<double>(i, 0) = u.x();
    out.at<double>(i, 1) = u.y();
  }
  return out;
}

// Rows whose Sampson distance to `model` (E or F, in the points' units)
// is within `threshold`.
int CountEpipolarInliers(const Eigen::Matrix3d& model, const cv::Mat& points1,
                         const cv::Mat& points2, double threshold) {
  int count = 0;
  for (int i = 0; i < points1.rows; ++i) {
    const Eigen::Vector2d x1(points1.at<double>(i, 0),
                             points1.at<double>(i, 1));
    const Eigen::Vector2d x2(points2.at<double>(i, 0),
                             points2.at<double>(i, 1));
    count += SampsonDistance(model, x1, x2) <= threshold;
  }
  return count;
}

// Fundamental matrix by USAC on pixels; fills F and num_inliers_F (the
// matches within the threshold of F's Sampson distance, the same measure
// E's inliers are counted with) and returns that mask (empty if none).
cv::Mat EstimateFundamental(const cv::Mat& pixels1, const cv::Mat& pixels2,
                            const VerificationOptions& options,
                            TwoViewGeometry* geometry) {
  cv::Mat mask;
  const cv::Mat f = cv::findFundamentalMat(
      pixels1, pixels2, mask, MakeUsacParams(options, UsacModel::kFundamental));
  if (f.rows != 3 || f.cols != 3) return cv::Mat();
  geometry->F = ToEigen(f);
  for (int i = 0; i < pixels1.rows; ++i) {
    const Eigen::Vector2d x1(pixels1.at<double>(i, 0),
                             pixels1.at<double>(i, 1));
    const Eigen::Vector2d x2(pixels2.at<double>(i, 0),
                             pixels2.at<double>(i, 1));
    mask.at<uchar>(i) =
        SampsonDistance(geometry->F, x1, x2) <= options.max_error_px;
  }
  geometry->num_inliers_F = cv::countNonZero(mask);
  return mask;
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
  if (!(min_parallax_px >= 0)) return "min_parallax_px must be >= 0";
  if (!(max_rotation_std_px > 0)) return "max_rotation_std_px must be > 0";
  if (!(max_viewing_angle_deg > 0 && max_viewing_angle_deg <= 180)) {
    return "max_viewing_angle_deg must be in (0, 180]";
  }
  if (!(min_e_f_inlier_ratio > 0 && min_e_f_inlier_ratio <= 1)) {
    return "min_e_f_inlier_ratio must be in (0, 1]";
  }
  if (!(max_false_alarms > 0)) return "max_false_alarms must be > 0";
  return "";
}

TwoViewGeometry VerifyPair(const std::vector<Keypoint>& keypoints1,
                           const std::vector<Keypoint>& keypoints2,
                           const std::vector<FeatureMatch>& matches,
                           const Camera* camera1, const Camera* camera2,
                           const VerificationOptions& options,
                           CalibrationTrust trust) {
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
  if (static_cast<int>(matches.size()) < options.min_inliers) {
    geometry.rejection = PairRejection::kTooFewMatches;
    return geometry;
  }

  // Pixels, and (calibrated) normalised coordinates and the same scaled by
  // one common focal length, which is what USAC is given for E and H.
  const int n = static_cast<int>(matches.size());
  cv::Mat pixels1(n, 2, CV_64F), pixels2(n, 2, CV_64F);
  for (int i = 0; i < n; ++i) {
    const Keypoint& k1 = keypoints1[matches[i].idx1];
    const Keypoint& k2 = keypoints2[matches[i].idx2];
    pixels1.at<double>(i, 0) = k1.x;
    pixels1.at<double>(i, 1) = k1.y;
    pixels2.at<double>(i, 0) = k2.x;
    pixels2.at<double>(i, 1) = k2.y;
  }
  cv::Mat normalized1, normalized2, scaled1 = pixels1, scaled2 = pixels2;
  double focal = 1;
  if (calibrated) {
    focal = 0.5 * (MeanFocal(*camera1) + MeanFocal(*camera2));
    normalized1 = Normalize(*camera1, pixels1);
    normalized2 = Normalize(*camera2, pixels2);
    scaled1 = normalized1 * focal;
    scaled2 = normalized2 * focal;
  }

  cv::Mat e_mask;  // inliers of E in front of both cameras
  if (calibrated) {
    e_mask = EstimateEssentialPose(scaled1, scaled2, normalized1, normalized2,
                                   focal, options, &geometry);
    geometry.rotation_std_px = geometry.rotation_std_deg * M_PI / 180.0 * focal;
  }
  cv::Mat f_mask;  // inliers of F (pixels)
  int f_epipolar = 0;
  if (!calibrated || trust == CalibrationTrust::kPrior) {
    f_mask = EstimateFundamental(pixels1, pixels2, options, &geometry);
    f_epipolar = geometry.num_inliers_F;
  }
  cv::Mat h_mask;
  const cv::Mat h =
      cv::findHomography(scaled1, scaled2, h_mask,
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

  // The prior checked against the data: E must explain nearly as many
  // matches (on the epipolar constraint alone, before cheirality, which F
  // has no equivalent of) as F does.
  bool use_essential = calibrated;
  if (calibrated && trust == CalibrationTrust::kPrior && f_epipolar > 0) {
    const int e_epipolar = CountEpipolarInliers(
        geometry.E, normalized1, normalized2, options.max_error_px / focal);
    if (e_epipolar < options.min_e_f_inlier_ratio * f_epipolar) {
      use_essential = false;
      geometry.risks |= kRiskCalibrationMismatch;
    }
  }
  const int model_inliers =
      use_essential ? geometry.num_inliers_E : geometry.num_inliers_F;
  const cv::Mat& model_mask = use_essential ? e_mask : f_mask;
  if (std::max(model_inliers, geometry.num_inliers_H) < options.min_inliers) {
    geometry.rejection = PairRejection::kTooFewInliers;
    return geometry;  // kDegenerate, no inlier matches, no pose
  }
  // Which models explain more than chance would.
  const Extent extent1 = ImageExtent(camera1, keypoints1);
  const Extent extent2 = ImageExtent(camera2, keypoints2);
  const double log_max_nfa = std::log(options.max_false_alarms);
  const double line_chance =
      0.5 *
      (EpipolarChance(options.max_error_px, extent1.width, extent1.height) +
       EpipolarChance(options.max_error_px, extent2.width, extent2.height));
  const double point_chance =
      0.5 * (PointChance(options.max_error_px, extent1.width, extent1.height) +
             PointChance(options.max_error_px, extent2.width, extent2.height));
  const bool model_significant =
      model_inliers >= options.min_inliers &&
      LogFalseAlarms(n, model_inliers, use_essential ? 5 : 7, line_chance) <
          log_max_nfa;
  const bool h_significant =
      geometry.num_inliers_H >= options.min_inliers &&
      LogFalseAlarms(n, geometry.num_inliers_H, 4, point_chance) < log_max_nfa;
  if (!model_significant && !h_significant) {
    geometry.rejection = PairRejection::kChanceInliers;
    return geometry;
  }
  geometry.has_relative_pose = use_essential && model_significant;
  if (!model_significant ||
      geometry.num_inliers_H >= options.planar_inlier_ratio * model_inliers) {
    // A plane or a rotation explains the matches. Without intrinsics there
    // is no angle to tell them apart: call it planar.
    const double parallax_px =
        geometry.triangulation_angle_deg * M_PI / 180.0 * focal;
    const bool panoramic = use_essential && geometry.has_relative_pose &&
                           parallax_px < options.min_parallax_px;
    geometry.type = panoramic ? TwoViewGeometryType::kPanoramic
                              : TwoViewGeometryType::kPlanar;
    // As COLMAP: keep whichever model explains more matches.
    const bool h_wins =
        !model_significant || geometry.num_inliers_H > model_inliers;
    geometry.inlier_matches = Select(matches, h_wins ? h_mask : model_mask);
    return geometry;
  }
  if (!use_essential) {
    geometry.type = TwoViewGeometryType::kUncalibrated;
    geometry.inlier_matches = Select(matches, f_mask);
    return geometry;
  }
  if (!std::isfinite(geometry.rotation_std_px) || !geometry.has_relative_pose) {
    // Enough inliers, but they do not determine a pose.
    geometry.type = TwoViewGeometryType::kDegenerate;
    geometry.rejection = PairRejection::kUndeterminedPose;
    geometry.has_relative_pose = false;
    return geometry;
  }
  geometry.type = TwoViewGeometryType::kCalibrated;
  geometry.inlier_matches = Select(matches, e_mask);
  if (!(geometry.rotation_std_px <= options.max_rotation_std_px)) {
    geometry.risks |= kRiskUncertainPose;
  }
  if (ViewingAngleDeg(geometry.R) > options.max_viewing_angle_deg) {
    geometry.risks |= kRiskWideViewpoint;
  }
  // A flagged pose is not offered as a relative pose; its matches stay.
  if ((geometry.risks & (kRiskUncertainPose | kRiskWideViewpoint)) != 0) {
    geometry.has_relative_pose = false;
  }
  return geometry;
}

}  // namespace vantage
