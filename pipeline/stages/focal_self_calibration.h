// Focal lengths checked against the data. A photo's EXIF focal length is a
// prior, and sometimes a confidently wrong one (a phone that writes a
// nominal 35 mm equivalent, a crop, a resize). Two kinds of evidence:
//  - verification already compared the prior with the data pair by pair:
//    a pair whose essential matrix explains markedly fewer matches than
//    its fundamental matrix is flagged kRiskCalibrationMismatch; when most
//    of a camera's pairs are, its prior is not trusted;
//  - each pair's fundamental matrix F (pixels, no focal length involved)
//    says which focal lengths fit it: for a candidate focal f, the
//    essential matrix nearest to K2' F K1 (two equal singular values) is
//    turned back into pixels and scored on the pair's inliers by the
//    truncated squared Sampson error, in pixels. Summed over a camera's
//    pairs, the score is lowest near the true focal length. Pairs whose
//    motion does not determine the focal length (translation along the
//    axis, parallel axes) score alike at every f and do not move it.
// Where the data's estimate is sharp and stable (both halves of the pairs
// agree) and the prior is far from it, the data's value replaces the
// prior. Where the pairs rejected a prior but the data cannot say better,
// the prior's value stays, no longer trusted. A guess is replaced by any
// reliable estimate.
#pragma once

#include <map>
#include <set>
#include <string>
#include <vector>

#include "pipeline/model/feature_types.h"
#include "pipeline/model/types.h"

namespace vantage {

struct FocalCalibrationOptions {
  // Pairs with fewer F inliers are not used: F from few matches is too
  // noisy to say anything about the focal length.
  int min_pair_inliers = 30;
  // A camera needs this many usable pairs for a data estimate: one pair's
  // criterion is flat in some motions (translation along the axis).
  int min_pairs = 3;
  // Search range, as multiples of the image's longest side (fields of view
  // from about 150 down to 6 degrees).
  double min_focal_factor = 0.25;
  double max_focal_factor = 10.0;
  // The prior stands when it is within this factor of the data's
  // estimate (the criterion's own precision on real pairs is a few per
  // cent; the mapper's bundle adjustment refines whichever is kept).
  double max_prior_ratio = 1.15;
  // The prior is rejected when more than this share of the camera's pairs
  // verified with it were flagged kRiskCalibrationMismatch.
  double max_mismatch_share = 0.5;
  // Residuals are truncated here (pixels): correspondences further from
  // the candidate geometry count as this much, as in MSAC; about the SIFT
  // localisation error, so the score measures the fit of the inliers.
  double truncation_px = 2.0;
  // The estimate counts only if moving the focal length by
  // `sharpness_factor` either way raises the score by at least
  // `min_sharpness` of the score's whole range over the search: a flat
  // curve says nothing.
  double sharpness_factor = 1.3;
  double min_sharpness = 0.2;
  // The estimates from the two halves of the camera's pairs (alternate
  // pairs by inlier count) must agree within this factor, or the data is
  // not believed: its own scatter is then larger than the prior's error
  // it would correct.
  double max_half_disagreement = 1.15;
  // At most this many inliers of a pair (evenly spaced) and pairs of a
  // camera (those with the most inliers) are scored: enough for a per-cent
  // estimate, bounded on large folders.
  int max_inliers_per_pair = 200;
  int max_pairs_per_camera = 100;
};

// What the estimate needs of one verified pair: its cameras, geometry and
// inlier pixels.
struct FocalPair {
  CameraId camera1 = 0, camera2 = 0;
  TwoViewGeometryType type = TwoViewGeometryType::kUndefined;
  uint32_t risks = kRiskNone;
  Eigen::Matrix3d F = Eigen::Matrix3d::Zero();  // pixels
  int inliers = 0;
  std::vector<Eigen::Vector2d> x1, x2;  // inlier pixels (may be subsampled)
};

struct FocalCalibrationInput {
  std::map<CameraId, Camera> cameras;    // starting intrinsics
  std::map<CameraId, bool> prior_known;  // EXIF prior (true) or a guess
  std::set<CameraId> to_calibrate;       // the others are held as they are
  std::vector<FocalPair> pairs;
};

struct FocalEstimate {
  CameraId camera_id = 0;
  double prior_px = 0;         // the focal length the camera came with
  bool prior_trusted = false;  // the prior was known (EXIF), not a guess
  double data_px = 0;          // the estimate from the pairs, 0 if none
  double data_even_px = 0;     // from every other pair, and the rest
  double data_odd_px = 0;
  int pairs_used = 0;
  int pairs_mismatched = 0;  // of those verified with the prior
  int pairs_with_prior = 0;
  double sharpness = 0;   // relative rise of the score away from data_px
  std::string decision;   // "prior kept", "data", "no estimate", ...
  bool replaced = false;  // data_px replaces the prior
  bool trusted = false;   // the focal length kept is a trusted prior
};

// Estimates the focal length of every camera in `to_calibrate` and says
// per camera whether the data replaces its prior. Deterministic.
std::vector<FocalEstimate> CalibrateFocalLengths(
    const FocalCalibrationInput& input,
    const FocalCalibrationOptions& options = {});

// The score of one pair: F (pixels), the inlier pixels `x1`, `x2`, the
// candidate focal lengths and principal points; the sum over inliers of
// min(d^2, truncation^2), d the Sampson distance in pixels to the nearest
// essential matrix's fundamental matrix. Exposed for tests.
double EssentialFitScore(const Eigen::Matrix3d& F,
                         const std::vector<Eigen::Vector2d>& x1,
                         const std::vector<Eigen::Vector2d>& x2, double f1,
                         const Eigen::Vector2d& c1, double f2,
                         const Eigen::Vector2d& c2, double truncation_px);

}  // namespace vantage
