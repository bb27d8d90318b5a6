#include "pipeline/sfm/triangulation.h"

#include <Eigen/QR>
#include <Eigen/SVD>
#include <cmath>

namespace vantage {

std::string TriangulationOptions::Check() const {
  if (!(min_angle_deg >= 0 && min_angle_deg < 90)) {
    return "triangulation: min angle must be in [0, 90) degrees";
  }
  if (!(max_reprojection_px > 0)) {
    return "triangulation: max reprojection error must be positive";
  }
  return "";
}

std::optional<Eigen::Vector3d> TriangulateDlt(
    const std::vector<const Pose*>& poses,
    const std::vector<Eigen::Vector2d>& normalized) {
  const int n = static_cast<int>(poses.size());
  if (n < 2) return std::nullopt;
  Eigen::Matrix<double, Eigen::Dynamic, 4> a(2 * n, 4);
  for (int i = 0; i < n; ++i) {
    Eigen::Matrix<double, 3, 4> p;
    p.leftCols<3>() = poses[i]->Rotation();
    p.col(3) = poses[i]->Translation();
    a.row(2 * i) = normalized[i].x() * p.row(2) - p.row(0);
    a.row(2 * i + 1) = normalized[i].y() * p.row(2) - p.row(1);
  }
  // The right singular vector of A's smallest singular value. A = Q R
  // (Householder, backward stable) has R's right singular vectors, so the
  // SVD runs on the 4x4 R: a fixed-size Jacobi SVD instead of a dynamic
  // one over 2n rows, the same vector to rounding (unlike the eigenvectors
  // of A^T A, which square A's condition number).
  // (n >= 2, so A has at least 4 rows.)
  const Eigen::HouseholderQR<Eigen::Matrix<double, Eigen::Dynamic, 4>> qr(a);
  const Eigen::Matrix4d r =
      qr.matrixQR().topRows<4>().triangularView<Eigen::Upper>();
  Eigen::JacobiSVD<Eigen::Matrix4d> svd(r, Eigen::ComputeFullV);
  const Eigen::Vector4d h = svd.matrixV().col(3);
  if (std::abs(h[3]) < 1e-12 * h.head<3>().norm()) return std::nullopt;
  return Eigen::Vector3d(h.head<3>() / h[3]);
}

double TriangulationAngleDeg(const Eigen::Vector3d& center1,
                             const Eigen::Vector3d& center2,
                             const Eigen::Vector3d& point) {
  const Eigen::Vector3d r1 = center1 - point, r2 = center2 - point;
  const double c = r1.dot(r2) / (r1.norm() * r2.norm());
  return std::acos(std::clamp(c, -1.0, 1.0)) * 180.0 / M_PI;
}

double MaxTriangulationAngleDeg(const std::vector<Eigen::Vector3d>& centers,
                                const Eigen::Vector3d& point) {
  double best = 0;
  for (size_t i = 0; i < centers.size(); ++i) {
    for (size_t j = i + 1; j < centers.size(); ++j) {
      best =
          std::max(best, TriangulationAngleDeg(centers[i], centers[j], point));
    }
  }
  return best;
}

namespace {

struct View {
  const Image* image;
  Eigen::Vector2d pixel;
  Eigen::Vector2d normalized;
};

// Views whose reprojection of `xyz` is in front and within the threshold.
std::vector<size_t> ViewsAgreeing(const Reconstruction& rec,
                                  const std::vector<View>& views,
                                  const Eigen::Vector3d& xyz,
                                  double max_error) {
  std::vector<size_t> agree;
  for (size_t i = 0; i < views.size(); ++i) {
    const auto pixel = rec.Project(*views[i].image, xyz);
    if (pixel && (*pixel - views[i].pixel).norm() <= max_error) {
      agree.push_back(i);
    }
  }
  return agree;
}

std::optional<Eigen::Vector3d> Dlt(const std::vector<View>& views,
                                   const std::vector<size_t>& which) {
  std::vector<const Pose*> poses;
  std::vector<Eigen::Vector2d> normalized;
  for (size_t i : which) {
    poses.push_back(&views[i].image->pose);
    normalized.push_back(views[i].normalized);
  }
  return TriangulateDlt(poses, normalized);
}

}  // namespace

std::optional<TriangulatedPoint> TriangulateTrack(
    const Reconstruction& reconstruction,
    const std::vector<TrackElement>& elements,
    const TriangulationOptions& options) {
  std::vector<View> views;
  for (const TrackElement& el : elements) {
    const Image& image = reconstruction.image(el.image_id);
    const Camera& camera = reconstruction.camera(image.camera_id);
    const Eigen::Vector2d& pixel = image.observations.at(el.point2d_idx).xy;
    views.push_back(
        {&image, pixel,
         PixelToNormalized(camera.model, camera.params.data(), pixel)});
  }
  if (views.size() < 2) return std::nullopt;
  std::vector<size_t> all(views.size());
  for (size_t i = 0; i < all.size(); ++i) all[i] = i;

  // All views first; if some disagree, every pair of views proposes a
  // point (a small exhaustive RANSAC: tracks are short) and the largest
  // agreeing set is re-triangulated.
  std::vector<size_t> best;
  const std::optional<Eigen::Vector3d> from_all = Dlt(views, all);
  if (from_all) {
    best = ViewsAgreeing(reconstruction, views, *from_all,
                         options.max_reprojection_px);
  }
  if (best.size() < views.size()) {
    // No pair can do better than every view: the first that reaches it
    // ends the search (the one the whole search would keep).
    const size_t n = std::min<size_t>(views.size(), 12);
    for (size_t i = 0; i < n && best.size() < views.size(); ++i) {
      for (size_t j = i + 1; j < n && best.size() < views.size(); ++j) {
        const auto xyz = Dlt(views, {i, j});
        if (!xyz) continue;
        auto agree = ViewsAgreeing(reconstruction, views, *xyz,
                                   options.max_reprojection_px);
        if (agree.size() > best.size()) best = std::move(agree);
      }
    }
  }
  if (best.size() < 2) return std::nullopt;
  // Every view agreeing: the set is the one already triangulated.
  const std::optional<Eigen::Vector3d> xyz =
      best.size() == views.size() ? from_all : Dlt(views, best);
  if (!xyz) return std::nullopt;
  TriangulatedPoint out;
  out.xyz = *xyz;
  out.accepted =
      ViewsAgreeing(reconstruction, views, *xyz, options.max_reprojection_px);
  if (out.accepted.size() < 2) return std::nullopt;
  std::vector<Eigen::Vector3d> centers;
  for (size_t i : out.accepted)
    centers.push_back(views[i].image->pose.Center());
  if (MaxTriangulationAngleDeg(centers, *xyz) < options.min_angle_deg) {
    return std::nullopt;
  }
  return out;
}

}  // namespace vantage
