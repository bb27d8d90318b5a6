#include "pipeline/sfm/triangulation.h"

#include <Eigen/Geometry>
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

namespace {

using ProjectionMatrix = Eigen::Matrix<double, 3, 4>;

ProjectionMatrix ProjectionOf(const Pose& pose) {
  ProjectionMatrix p;
  p.leftCols<3>() = pose.Rotation();
  p.col(3) = pose.Translation();
  return p;
}

// DLT from each view's [R | t] and normalised point.
template <class MatrixOf, class PointOf>
std::optional<Eigen::Vector3d> Dlt(int n, const MatrixOf& matrix_of,
                                   const PointOf& point_of) {
  if (n < 2) return std::nullopt;
  Eigen::Matrix<double, Eigen::Dynamic, 4> a(2 * n, 4);
  for (int i = 0; i < n; ++i) {
    const ProjectionMatrix& p = matrix_of(i);
    const Eigen::Vector2d& x = point_of(i);
    a.row(2 * i) = x.x() * p.row(2) - p.row(0);
    a.row(2 * i + 1) = x.y() * p.row(2) - p.row(1);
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

}  // namespace

std::optional<Eigen::Vector3d> TriangulateDlt(
    const std::vector<const Pose*>& poses,
    const std::vector<Eigen::Vector2d>& normalized) {
  std::vector<ProjectionMatrix> matrices;
  for (const Pose* pose : poses) matrices.push_back(ProjectionOf(*pose));
  return Dlt(
      static_cast<int>(poses.size()),
      [&](int i) -> const ProjectionMatrix& { return matrices[i]; },
      [&](int i) -> const Eigen::Vector2d& { return normalized[i]; });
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

// One observation of the track, with what every hypothesis needs of its
// image computed once: the pose as a matrix and the camera centre (a
// pose's rotation costs trigonometry each time it is built from its
// angle-axis, and a track's views are projected for every pair of views).
struct View {
  const Camera* camera;
  ProjectionMatrix projection;  // [R | t], world to camera
  Eigen::Vector3d center;
  Eigen::Vector3d ray;  // world direction of the line of sight
  Eigen::Vector2d pixel;
  Eigen::Vector2d normalized;
};

// Whether `xyz` is in front of the view and reprojects within `max_error`
// pixels of its feature (what Reconstruction::Project and a distance
// check say, from the cached matrix).
bool Agrees(const View& view, const Eigen::Vector3d& xyz, double max_error) {
  const auto pixel = ProjectInFront(
      view.camera->model, view.camera->params.data(),
      view.projection.leftCols<3>() * xyz + view.projection.col(3));
  return pixel && (*pixel - view.pixel).squaredNorm() <= max_error * max_error;
}

// Views whose reprojection of `xyz` is in front and within the threshold.
std::vector<size_t> ViewsAgreeing(const std::vector<View>& views,
                                  const Eigen::Vector3d& xyz,
                                  double max_error) {
  std::vector<size_t> agree;
  for (size_t i = 0; i < views.size(); ++i) {
    if (Agrees(views[i], xyz, max_error)) agree.push_back(i);
  }
  return agree;
}

std::optional<Eigen::Vector3d> Dlt(const std::vector<View>& views,
                                   const std::vector<size_t>& which) {
  return Dlt(
      static_cast<int>(which.size()),
      [&](int i) -> const ProjectionMatrix& {
        return views[which[i]].projection;
      },
      [&](int i) -> const Eigen::Vector2d& {
        return views[which[i]].normalized;
      });
}

// A pair's proposal for the search: the midpoint of the shortest segment
// between the two rays (a few dozen operations where a DLT factors a
// matrix; the proposal only has to land within the gate of the views
// that see the point, and the agreeing set is then triangulated by DLT).
// nullopt for rays too close to parallel to meet anywhere definite.
std::optional<Eigen::Vector3d> RayMidpoint(const View& a, const View& b) {
  const Eigen::Vector3d w = a.center - b.center;
  const double aa = a.ray.dot(a.ray), ab = a.ray.dot(b.ray),
               bb = b.ray.dot(b.ray);
  const double da = a.ray.dot(w), db = b.ray.dot(w);
  const double denominator = aa * bb - ab * ab;  // |a x b|^2
  if (!(denominator > 1e-12 * aa * bb)) return std::nullopt;
  const double sa = (ab * db - bb * da) / denominator;
  const double sb = (aa * db - ab * da) / denominator;
  return 0.5 * (a.center + sa * a.ray + b.center + sb * b.ray);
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
    View view;
    view.camera = &camera;
    view.projection = ProjectionOf(image.pose);
    const Eigen::Matrix3d rt = view.projection.leftCols<3>().transpose();
    view.center = -rt * view.projection.col(3);
    view.pixel = image.observations.at(el.point2d_idx).xy;
    view.normalized =
        PixelToNormalized(camera.model, camera.params.data(), view.pixel);
    // The line of sight through (x/z, y/z, 1), in the world frame (its
    // sign does not matter to the midpoint, which works on lines).
    view.ray = rt * view.normalized.homogeneous();
    views.push_back(view);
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
    best = ViewsAgreeing(views, *from_all, options.max_reprojection_px);
  }
  if (best.size() < views.size()) {
    // No pair can do better than every view: the first that reaches it
    // ends the search (the one the whole search would keep).
    const size_t n = std::min<size_t>(views.size(), 12);
    for (size_t i = 0; i < n && best.size() < views.size(); ++i) {
      for (size_t j = i + 1; j < n && best.size() < views.size(); ++j) {
        const auto xyz = RayMidpoint(views[i], views[j]);
        if (!xyz) continue;
        auto agree = ViewsAgreeing(views, *xyz, options.max_reprojection_px);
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
  out.accepted = ViewsAgreeing(views, *xyz, options.max_reprojection_px);
  if (out.accepted.size() < 2) return std::nullopt;
  std::vector<Eigen::Vector3d> centers;
  for (size_t i : out.accepted) centers.push_back(views[i].center);
  if (MaxTriangulationAngleDeg(centers, *xyz) < options.min_angle_deg) {
    return std::nullopt;
  }
  return out;
}

}  // namespace vantage
