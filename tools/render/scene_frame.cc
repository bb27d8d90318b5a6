#include "tools/render/scene_frame.h"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <vector>

namespace vantage {
namespace {

// Percentiles and PCA use at most this many evenly spread points: a 1M
// point cloud needs no more to place its box and axes.
constexpr size_t kMaxSample = 200'000;

std::vector<Eigen::Vector3d> SamplePoints(const PointCloud& cloud) {
  const size_t n = cloud.xyz.size();
  const size_t stride = std::max<size_t>(1, n / kMaxSample);
  std::vector<Eigen::Vector3d> sample;
  sample.reserve(n / stride + 1);
  for (size_t i = 0; i < n; i += stride) {
    const Eigen::Vector3d p = cloud.xyz[i].cast<double>();
    if (p.allFinite()) sample.push_back(p);
  }
  return sample;
}

// Unit vector of `v` with its component along unit `axis` removed; zero
// when nothing is left.
Eigen::Vector3d Orthogonalised(const Eigen::Vector3d& v,
                               const Eigen::Vector3d& axis) {
  const Eigen::Vector3d w = v - v.dot(axis) * axis;
  const double norm = w.norm();
  return norm > 1e-9 ? Eigen::Vector3d(w / norm) : Eigen::Vector3d::Zero();
}

// Any unit vector at right angles to unit `axis`.
Eigen::Vector3d AnyOrthogonal(const Eigen::Vector3d& axis) {
  Eigen::Vector3d w = Orthogonalised(Eigen::Vector3d::UnitZ(), axis);
  if (w.isZero()) w = Orthogonalised(Eigen::Vector3d::UnitX(), axis);
  return w;
}

// Principal axes of the points inside the robust box, largest variance
// last (Eigen's order); identity when there are too few points.
Eigen::Matrix3d PrincipalAxes(const std::vector<Eigen::Vector3d>& points,
                              const Eigen::Vector3d& low,
                              const Eigen::Vector3d& high) {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  std::vector<const Eigen::Vector3d*> inside;
  for (const Eigen::Vector3d& p : points) {
    if ((p.array() >= low.array()).all() && (p.array() <= high.array()).all()) {
      inside.push_back(&p);
      mean += p;
    }
  }
  if (inside.size() < 3) return Eigen::Matrix3d::Identity();
  mean /= static_cast<double>(inside.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const Eigen::Vector3d* p : inside) {
    const Eigen::Vector3d d = *p - mean;
    cov += d * d.transpose();
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(cov);
  return solver.eigenvectors();
}

}  // namespace

double Quantile(std::vector<double>& values, double q) {
  if (values.empty()) return 0;
  const size_t k =
      std::min(values.size() - 1,
               static_cast<size_t>(std::llround(q * (values.size() - 1))));
  std::nth_element(values.begin(), values.begin() + k, values.end());
  return values[k];
}

std::vector<const Image*> RegisteredImagesOf(
    const Reconstruction* reconstruction) {
  std::vector<const Image*> images;
  if (reconstruction == nullptr) return images;
  for (const auto& [id, image] : reconstruction->images()) {
    if (image.registered) images.push_back(&image);
  }
  return images;
}

SceneFrame ComputeSceneFrame(const PointCloud& cloud,
                             const Reconstruction* reconstruction) {
  SceneFrame frame;
  const std::vector<Eigen::Vector3d> sample = SamplePoints(cloud);
  const std::vector<const Image*> images = RegisteredImagesOf(reconstruction);

  Eigen::Vector3d low = Eigen::Vector3d::Zero(), high = low;
  if (!sample.empty()) {
    std::vector<double> values(sample.size());
    for (int axis = 0; axis < 3; ++axis) {
      for (size_t i = 0; i < sample.size(); ++i) values[i] = sample[i][axis];
      low[axis] = Quantile(values, 0.01);
      high[axis] = Quantile(values, 0.99);
    }
  } else if (!images.empty()) {
    low = high = images[0]->pose.Center();
    for (const Image* image : images) {
      low = low.cwiseMin(image->pose.Center());
      high = high.cwiseMax(image->pose.Center());
    }
  }
  frame.centre = 0.5 * (low + high);
  frame.extent = (high - low).norm();
  if (!(frame.extent > 0) || !std::isfinite(frame.extent)) frame.extent = 1;

  Eigen::Vector3d up = Eigen::Vector3d::Zero();
  Eigen::Vector3d viewing = Eigen::Vector3d::Zero();
  Eigen::Vector3d camera_mean = Eigen::Vector3d::Zero();
  for (const Image* image : images) {
    const Eigen::Matrix3d r = image->pose.Rotation();
    up -= r.row(1).transpose();  // world direction of the image's -y
    viewing += r.row(2).transpose();
    camera_mean += image->pose.Center();
  }
  if (up.norm() > 0.3 * static_cast<double>(images.size()) && !images.empty()) {
    frame.from_cameras = true;
    frame.up = up.normalized();
    frame.forward = Orthogonalised(viewing, frame.up);
    // Cameras all around an object look in every direction: use the way
    // from the cameras to the scene instead.
    if (viewing.norm() < 0.3 * static_cast<double>(images.size())) {
      camera_mean /= static_cast<double>(images.size());
      const Eigen::Vector3d towards =
          Orthogonalised(frame.centre - camera_mean, frame.up);
      if (!towards.isZero()) frame.forward = towards;
    }
    if (frame.forward.isZero()) frame.forward = AnyOrthogonal(frame.up);
  } else {
    const Eigen::Matrix3d axes = PrincipalAxes(sample, low, high);
    frame.forward = axes.col(0);
    frame.up = axes.col(1);
    if (frame.up.dot(-Eigen::Vector3d::UnitY()) < 0) frame.up = -frame.up;
    if (frame.forward.dot(Eigen::Vector3d::UnitZ()) < 0) {
      frame.forward = -frame.forward;
    }
  }
  frame.right = frame.forward.cross(frame.up).normalized();
  return frame;
}

}  // namespace vantage
