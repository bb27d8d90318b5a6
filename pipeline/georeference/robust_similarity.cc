#include "pipeline/georeference/robust_similarity.h"

#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>

namespace vantage {
namespace {

// RMS distance of `points` from the best line through them (the second
// singular value of the centred set, per point) and the line's direction.
double SpreadAcrossLine(const std::vector<Eigen::Vector3d>& points,
                        Eigen::Vector3d* direction) {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& p : points) mean += p;
  mean /= static_cast<double>(points.size());
  Eigen::MatrixXd centred(points.size(), 3);
  for (size_t i = 0; i < points.size(); ++i) {
    centred.row(i) = (points[i] - mean).transpose();
  }
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(centred, Eigen::ComputeThinV);
  *direction = svd.matrixV().col(0);
  return svd.singularValues()(1) / std::sqrt(double(points.size()));
}

std::string Metres(double m) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%g", m);
  return buf;
}

struct Score {
  int inliers = 0;
  double sum_squared = 0;  // of the inliers' residuals: breaks ties
  bool BetterThan(const Score& o) const {
    return inliers != o.inliers ? inliers > o.inliers
                                : sum_squared < o.sum_squared;
  }
};

}  // namespace

RobustSimilarity FitRobustSimilarity(
    const std::vector<Eigen::Vector3d>& model,
    const std::vector<Eigen::Vector3d>& measured,
    const RobustSimilarityOptions& options) {
  RobustSimilarity out;
  const size_t n = model.size();
  if (n < 3) {
    out.why = "only " + std::to_string(n) + " position(s); three are needed";
    return out;
  }
  const double t = options.inlier_threshold_m;
  auto score = [&](const Similarity3& s, std::vector<bool>* in) {
    Score sc;
    for (size_t i = 0; i < n; ++i) {
      const double d = (s.Apply(model[i]) - measured[i]).norm();
      const bool ok = d <= t;
      if (in != nullptr) (*in)[i] = ok;
      if (ok) {
        ++sc.inliers;
        sc.sum_squared += d * d;
      }
    }
    return sc;
  };
  auto fit = [&](const std::vector<size_t>& use) {
    std::vector<Eigen::Vector3d> a, b;
    for (size_t i : use) {
      a.push_back(model[i]);
      b.push_back(measured[i]);
    }
    return FitSimilarity(a, b);
  };
  // A triple of measurements closer to a line than the threshold cannot
  // fix the rotation: not a sample.
  auto usable_triple = [&](size_t i, size_t j, size_t k) {
    const Eigen::Vector3d u = measured[j] - measured[i];
    const Eigen::Vector3d v = measured[k] - measured[i];
    const double longest = std::max({u.norm(), v.norm(), (v - u).norm()});
    const double min_height =
        options.allow_on_a_line ? 1e-6 * longest : 0.5 * t;
    return longest > 0 && u.cross(v).norm() / longest > min_height;
  };

  Similarity3 best;
  Score best_score;
  bool any = false;
  auto try_triple = [&](size_t i, size_t j, size_t k) {
    if (!usable_triple(i, j, k)) return;
    const Similarity3 s = fit({i, j, k});
    if (!(s.scale > 0) || !s.translation.allFinite()) return;
    const Score sc = score(s, nullptr);
    if (!any || sc.BetterThan(best_score)) {
      best = s;
      best_score = sc;
      any = true;
    }
  };
  const double triples = double(n) * (n - 1) * (n - 2) / 6;
  if (triples <= options.max_samples) {
    for (size_t i = 0; i < n; ++i)
      for (size_t j = i + 1; j < n; ++j)
        for (size_t k = j + 1; k < n; ++k) try_triple(i, j, k);
  } else {
    std::mt19937 rng(options.seed);
    std::uniform_int_distribution<size_t> pick(0, n - 1);
    for (int it = 0; it < options.max_samples; ++it) {
      const size_t i = pick(rng), j = pick(rng), k = pick(rng);
      if (i != j && j != k && i != k) try_triple(i, j, k);
    }
  }
  if (!any) {
    out.why = "the " + std::to_string(n) +
              " measured positions lie on one line (within " + Metres(t) +
              " m): the rotation about it is undetermined";
    return out;
  }
  if (best_score.inliers < 3) {
    out.why = "no three positions agree within " + Metres(t) + " m";
    return out;
  }
  // Least squares on the inliers, re-scored, twice.
  std::vector<bool> in(n);
  score(best, &in);
  for (int round = 0; round < 2; ++round) {
    std::vector<size_t> use;
    for (size_t i = 0; i < n; ++i) {
      if (in[i]) use.push_back(i);
    }
    const Similarity3 refit = fit(use);
    std::vector<bool> refit_in(n);
    if (score(refit, &refit_in).inliers < 3) break;
    best = refit;
    in = refit_in;
  }
  std::vector<Eigen::Vector3d> inlier_points;
  for (size_t i = 0; i < n; ++i) {
    if (in[i]) inlier_points.push_back(measured[i]);
  }
  out.spread_across_line_m =
      SpreadAcrossLine(inlier_points, &out.line_direction);
  out.on_a_line = out.spread_across_line_m < 0.5 * t;
  if (out.on_a_line && !options.allow_on_a_line) {
    out.why = "the " + std::to_string(inlier_points.size()) +
              " agreeing positions lie on one line (within " + Metres(t) +
              " m): the rotation about it is undetermined";
    return out;
  }
  out.found = true;
  out.model_to_measured = best;
  out.inlier = in;
  RescoreSimilarity(model, measured, &out);
  return out;
}

void RescoreSimilarity(const std::vector<Eigen::Vector3d>& model,
                       const std::vector<Eigen::Vector3d>& measured,
                       RobustSimilarity* fit) {
  const size_t n = model.size();
  fit->residual_m.assign(n, 0);
  fit->inliers = 0;
  double sum = 0, sum_h = 0, sum_v = 0;
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d d =
        fit->model_to_measured.Apply(model[i]) - measured[i];
    fit->residual_m[i] = d.norm();
    if (!fit->inlier[i]) continue;
    ++fit->inliers;
    sum += d.squaredNorm();
    sum_h += d.head<2>().squaredNorm();
    sum_v += d.z() * d.z();
  }
  const double k = std::max(1, fit->inliers);
  fit->rms_m = std::sqrt(sum / k);
  fit->horizontal_rms_m = std::sqrt(sum_h / k);
  fit->vertical_rms_m = std::sqrt(sum_v / k);
}

}  // namespace vantage
