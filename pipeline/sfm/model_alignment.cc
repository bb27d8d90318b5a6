#include "pipeline/sfm/model_alignment.h"

#include <Eigen/Geometry>
#include <random>
#include <unordered_map>

namespace vantage {
namespace {

struct Correspondence {
  const Point3D* target;
  const Point3D* source;
};

// Track of each point of `model` (all its elements share one track).
std::unordered_map<TrackId, const Point3D*> PointsByTrack(
    const Reconstruction& model, const TrackSet& tracks) {
  std::unordered_map<TrackId, const Point3D*> out;
  for (const auto& [id, point] : model.points()) {
    if (point.track.empty()) continue;
    const TrackElement& el = point.track.front();
    if (const TrackId* t = tracks.Find(el.image_id, el.point2d_idx)) {
      out.emplace(*t, &point);
    }
  }
  return out;
}

// Every observation of `point` in `model` within `max_px` of where `xyz`
// projects.
bool ReprojectsEverywhere(const Reconstruction& model, const Point3D& point,
                          const Eigen::Vector3d& xyz, double max_px) {
  for (const TrackElement& el : point.track) {
    const Image& image = model.image(el.image_id);
    const auto p = model.Project(image, xyz);
    if (!p) return false;
    if ((*p - image.observations[el.point2d_idx].xy).norm() > max_px) {
      return false;
    }
  }
  return true;
}

Similarity3 FromUmeyama(const Eigen::Matrix4d& m) {
  Similarity3 s;
  s.scale = m.block<3, 3>(0, 0).col(0).norm();
  s.rotation = m.block<3, 3>(0, 0) / s.scale;
  s.translation = m.block<3, 1>(0, 3);
  return s;
}

Similarity3 Fit(const std::vector<Correspondence>& all,
                const std::vector<size_t>& use) {
  Eigen::Matrix3Xd src(3, use.size()), dst(3, use.size());
  for (size_t i = 0; i < use.size(); ++i) {
    src.col(i) = all[use[i]].source->xyz;
    dst.col(i) = all[use[i]].target->xyz;
  }
  return FromUmeyama(Eigen::umeyama(src, dst, true));
}

}  // namespace

Similarity3 FitSimilarity(const std::vector<Eigen::Vector3d>& source,
                          const std::vector<Eigen::Vector3d>& target) {
  Eigen::Matrix3Xd src(3, source.size()), dst(3, target.size());
  for (size_t i = 0; i < source.size(); ++i) {
    src.col(i) = source[i];
    dst.col(i) = target[i];
  }
  return FromUmeyama(Eigen::umeyama(src, dst, true));
}

void ApplySimilarity(const Similarity3& s, Reconstruction* reconstruction) {
  for (auto& [id, image] : reconstruction->mutable_images()) {
    image.pose = s.Apply(image.pose);
  }
  for (auto& [id, point] : reconstruction->mutable_points()) {
    point.xyz = s.Apply(point.xyz);
  }
}

Pose Similarity3::Apply(const Pose& pose) const {
  // x_cam = R_c X_s + t_c with X_s = R' (X_t - t) / s; the camera frame
  // scaled by s: x' = R_c R' (X_t - t) + s t_c.
  const Eigen::Matrix3d r = pose.Rotation() * rotation.transpose();
  return Pose::FromRotationTranslation(
      r, scale * pose.Translation() - r * translation);
}

Similarity3 Similarity3::Inverse() const {
  Similarity3 inv;
  inv.scale = 1 / scale;
  inv.rotation = rotation.transpose();
  inv.translation = -(inv.rotation * translation) / scale;
  return inv;
}

ModelAlignment AlignModels(const Reconstruction& target,
                           const Reconstruction& source, const TrackSet& tracks,
                           const ModelAlignmentOptions& options) {
  ModelAlignment result;
  const auto target_points = PointsByTrack(target, tracks);
  std::vector<Correspondence> shared;
  // Source points in id order: the RANSAC samples are deterministic.
  for (const auto& [id, point] : source.points()) {
    if (point.track.empty()) continue;
    const TrackElement& el = point.track.front();
    const TrackId* t = tracks.Find(el.image_id, el.point2d_idx);
    if (!t) continue;
    if (auto it = target_points.find(*t); it != target_points.end()) {
      shared.push_back({it->second, &point});
    }
  }
  result.shared_points = static_cast<int>(shared.size());
  if (result.shared_points < std::max(3, options.min_inliers)) return result;

  auto inliers_of = [&](const Similarity3& s) {
    const Similarity3 back = s.Inverse();
    std::vector<size_t> in;
    for (size_t i = 0; i < shared.size(); ++i) {
      const Correspondence& c = shared[i];
      if (ReprojectsEverywhere(target, *c.target, s.Apply(c.source->xyz),
                               options.max_reprojection_px) &&
          ReprojectsEverywhere(source, *c.source, back.Apply(c.target->xyz),
                               options.max_reprojection_px)) {
        in.push_back(i);
      }
    }
    return in;
  };
  std::mt19937 rng(options.seed);
  std::uniform_int_distribution<size_t> pick(0, shared.size() - 1);
  std::vector<size_t> best;
  for (int it = 0; it < options.iterations; ++it) {
    const size_t a = pick(rng), b = pick(rng), c = pick(rng);
    if (a == b || b == c || a == c) continue;
    const Similarity3 s = Fit(shared, {a, b, c});
    if (!(s.scale > 0) || !s.translation.allFinite()) continue;
    std::vector<size_t> in = inliers_of(s);
    if (in.size() > best.size()) best = std::move(in);
  }
  if (static_cast<int>(best.size()) < options.min_inliers) {
    result.inliers = static_cast<int>(best.size());
    return result;
  }
  // Refit on every inlier, and once more on the refit's inliers.
  Similarity3 s = Fit(shared, best);
  std::vector<size_t> refit = inliers_of(s);
  if (refit.size() >= best.size()) {
    best = std::move(refit);
    s = Fit(shared, best);
  }
  result.inliers = static_cast<int>(best.size());
  result.aligned = result.inliers >= options.min_inliers;
  result.source_to_target = s;
  return result;
}

}  // namespace vantage
