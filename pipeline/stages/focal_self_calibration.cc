#include "pipeline/stages/focal_self_calibration.h"

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <limits>
#include <unordered_map>

#include "pipeline/model/camera_model.h"

namespace vantage {
namespace {

// Grid step of the search, as a factor: 1%, below the estimate's own
// precision, and the mapper refines the result.
constexpr double kGridStep = 1.01;

Eigen::Vector2d PrincipalPoint(const Camera& camera) {
  const auto& pp = ModelInfo(camera.model).principal_point_indices;
  if (pp.size() == 2) return {camera.params[pp[0]], camera.params[pp[1]]};
  return {camera.width / 2.0, camera.height / 2.0};
}

Eigen::Matrix3d Intrinsics(double f, const Eigen::Vector2d& c) {
  Eigen::Matrix3d k;
  k << f, 0, c.x(), 0, f, c.y(), 0, 0, 1;
  return k;
}

// Planar and panoramic pairs have no well-defined F; F from few matches is
// too noisy to say anything about the focal length.
bool Usable(const FocalPair& p, const FocalCalibrationOptions& options) {
  return (p.type == TwoViewGeometryType::kCalibrated ||
          p.type == TwoViewGeometryType::kUncalibrated) &&
         p.inliers >= options.min_pair_inliers && !p.F.isZero() &&
         !p.x1.empty();
}

}  // namespace

double EssentialFitScore(const Eigen::Matrix3d& F,
                         const std::vector<Eigen::Vector2d>& x1,
                         const std::vector<Eigen::Vector2d>& x2, double f1,
                         const Eigen::Vector2d& c1, double f2,
                         const Eigen::Vector2d& c2, double truncation_px) {
  const Eigen::Matrix3d k1 = Intrinsics(f1, c1), k2 = Intrinsics(f2, c2);
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(
      k2.transpose() * F * k1, Eigen::ComputeFullU | Eigen::ComputeFullV);
  // The nearest essential matrix: singular values (1, 1, 0).
  const Eigen::Matrix3d e = svd.matrixU() *
                            Eigen::Vector3d(1, 1, 0).asDiagonal() *
                            svd.matrixV().transpose();
  const Eigen::Matrix3d f =
      k2.inverse().transpose() * e * k1.inverse();  // back to pixels
  const double cap = truncation_px * truncation_px;
  double score = 0;
  for (size_t i = 0; i < x1.size(); ++i) {
    const Eigen::Vector3d p1 = x1[i].homogeneous(), p2 = x2[i].homogeneous();
    const Eigen::Vector3d l1 = f * p1, l2 = f.transpose() * p2;
    const double num = p2.dot(l1);
    const double den = l1.head<2>().squaredNorm() + l2.head<2>().squaredNorm();
    score += den > 0 ? std::min(num * num / den, cap) : cap;
  }
  return score;
}

std::vector<FocalEstimate> CalibrateFocalLengths(
    const FocalCalibrationInput& input,
    const FocalCalibrationOptions& options) {
  std::map<CameraId, double> focal;  // current estimates
  for (const auto& [id, camera] : input.cameras) {
    focal[id] = MeanFocalLength(camera.model, camera.params.data());
  }
  std::vector<FocalEstimate> estimates;
  std::map<CameraId, std::vector<const FocalPair*>> pairs_of;
  for (CameraId id : input.to_calibrate) {
    FocalEstimate e;
    e.camera_id = id;
    e.prior_px = focal.at(id);
    e.prior_trusted = input.prior_known.count(id) && input.prior_known.at(id);
    std::vector<const FocalPair*>& mine = pairs_of[id];
    for (const FocalPair& p : input.pairs) {
      if (p.camera1 != id && p.camera2 != id) continue;
      // What verification said of the prior, pair by pair.
      if (e.prior_trusted && (p.type == TwoViewGeometryType::kCalibrated ||
                              p.type == TwoViewGeometryType::kUncalibrated)) {
        ++e.pairs_with_prior;
        e.pairs_mismatched += (p.risks & kRiskCalibrationMismatch) != 0;
      }
      if (Usable(p, options)) mine.push_back(&p);
    }
    std::stable_sort(mine.begin(), mine.end(),
                     [](const FocalPair* a, const FocalPair* b) {
                       return a->inliers > b->inliers;
                     });
    if (static_cast<int>(mine.size()) > options.max_pairs_per_camera) {
      mine.resize(options.max_pairs_per_camera);
    }
    estimates.push_back(e);
  }

  // The score of camera `id` at focal `f`, the other cameras at their
  // current estimates, over its pairs of the given parity (-1: all).
  auto score = [&](CameraId id, double f, int parity) {
    double sum = 0;
    const std::vector<const FocalPair*>& mine = pairs_of.at(id);
    for (size_t k = 0; k < mine.size(); ++k) {
      if (parity >= 0 && static_cast<int>(k % 2) != parity) continue;
      const FocalPair* p = mine[k];
      const Camera& a = input.cameras.at(p->camera1);
      const Camera& b = input.cameras.at(p->camera2);
      const double fa = p->camera1 == id ? f : focal.at(p->camera1);
      const double fb = p->camera2 == id ? f : focal.at(p->camera2);
      sum += EssentialFitScore(p->F, p->x1, p->x2, fa, PrincipalPoint(a), fb,
                               PrincipalPoint(b), options.truncation_px);
    }
    return sum;
  };
  struct Minimum {
    double focal = 0, sharpness = 0;
  };
  auto minimum = [&](CameraId id, int parity) {
    const Camera& camera = input.cameras.at(id);
    const double side = std::max(camera.width, camera.height);
    double best_f = 0, best = std::numeric_limits<double>::infinity();
    double worst = 0;
    for (double f = options.min_focal_factor * side;
         f <= options.max_focal_factor * side; f *= kGridStep) {
      const double value = score(id, f, parity);
      worst = std::max(worst, value);
      if (value < best) {
        best = value;
        best_f = f;
      }
    }
    const double away =
        std::min(score(id, best_f * options.sharpness_factor, parity),
                 score(id, best_f / options.sharpness_factor, parity));
    return Minimum{best_f, worst > best ? (away - best) / (worst - best) : 0};
  };

  // Coordinate descent: cameras seen in many pairs settle first and anchor
  // those (one image each, say) that only pair with others. Three rounds
  // are plenty: each camera's minimum moves little once its partners are
  // near theirs.
  std::stable_sort(estimates.begin(), estimates.end(),
                   [&](const FocalEstimate& a, const FocalEstimate& b) {
                     return pairs_of.at(a.camera_id).size() >
                            pairs_of.at(b.camera_id).size();
                   });
  for (int round = 0; round < 3; ++round) {
    for (FocalEstimate& e : estimates) {
      e.pairs_used = static_cast<int>(pairs_of.at(e.camera_id).size());
      if (e.pairs_used < options.min_pairs) continue;
      const Minimum all = minimum(e.camera_id, -1);
      e.data_px = all.focal;
      e.sharpness = all.sharpness;
      // Only a sharp minimum moves the estimate the others are judged by.
      if (e.sharpness >= options.min_sharpness) focal[e.camera_id] = all.focal;
    }
  }
  // The estimate is believed only when the two halves of the pairs find
  // the same minimum: a lens's distortion, a near-planar scene or motions
  // that leave the focal length undetermined make F-based estimates
  // wander, and then the halves disagree.
  for (FocalEstimate& e : estimates) {
    if (e.pairs_used < 2 * options.min_pairs) continue;
    e.data_even_px = minimum(e.camera_id, 0).focal;
    e.data_odd_px = minimum(e.camera_id, 1).focal;
  }

  for (FocalEstimate& e : estimates) {
    const bool rejected_by_pairs =
        e.prior_trusted && e.pairs_with_prior > 0 &&
        e.pairs_mismatched > options.max_mismatch_share * e.pairs_with_prior;
    if (e.pairs_used < options.min_pairs) e.data_px = 0;
    const bool sharp = e.data_px > 0 && e.sharpness >= options.min_sharpness;
    const bool halves_agree = e.data_even_px > 0 && e.data_odd_px > 0 &&
                              std::max(e.data_even_px, e.data_odd_px) <=
                                  options.max_half_disagreement *
                                      std::min(e.data_even_px, e.data_odd_px);
    const bool reliable = sharp && halves_agree;
    const double ratio =
        reliable ? std::max(e.data_px / e.prior_px, e.prior_px / e.data_px) : 1;
    const std::string why_not =
        e.pairs_used < options.min_pairs
            ? "no estimate: " + std::to_string(e.pairs_used) + " usable pairs"
        : !sharp ? "the data is inconclusive: no clear minimum"
        : !halves_agree
            ? "the data is inconclusive: the halves of the pairs disagree"
            : "";
    if (e.prior_trusted) {
      if (reliable && ratio > options.max_prior_ratio) {
        e.replaced = true;
        e.decision = rejected_by_pairs
                         ? "prior rejected by the pairs, replaced by the data"
                         : "prior replaced by the data";
      } else if (reliable) {
        e.trusted = true;
        e.decision = "prior kept (the data agrees)";
      } else if (rejected_by_pairs) {
        e.decision =
            "prior rejected by the pairs, kept as a guess (" + why_not + ")";
      } else {
        e.trusted = true;
        e.decision = "prior kept (" + why_not + ")";
      }
    } else if (reliable) {
      e.replaced = true;
      e.decision = "guess replaced by the data";
    } else {
      e.decision = "guess kept (" + why_not + ")";
    }
  }
  std::sort(estimates.begin(), estimates.end(),
            [](const FocalEstimate& a, const FocalEstimate& b) {
              return a.camera_id < b.camera_id;
            });
  return estimates;
}

}  // namespace vantage
