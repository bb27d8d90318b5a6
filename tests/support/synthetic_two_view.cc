#include "tests/support/synthetic_two_view.h"

#include <Eigen/Geometry>
#include <cmath>
#include <random>

#include "pipeline/model/camera_model.h"

namespace vantage {
namespace testing_data {

Eigen::Matrix3d Rotation(double degrees, const Eigen::Vector3d& axis) {
  return Eigen::AngleAxisd(degrees * M_PI / 180.0, axis.normalized())
      .toRotationMatrix();
}

TwoViewScene MakeTwoViewScene(const TwoViewSceneOptions& options) {
  TwoViewScene scene;
  scene.camera.camera_id = 1;
  const double w = options.width, h = 0.75 * w, f = 0.75 * w;
  scene.camera.width = options.width;
  scene.camera.height = static_cast<int>(h);
  if (options.radial_k != 0) {
    scene.camera.model = CameraModelId::kSimpleRadial;
    scene.camera.params = {f, w / 2, h / 2, options.radial_k};
  } else {
    scene.camera.model = CameraModelId::kPinhole;
    scene.camera.params = {f, f, w / 2, h / 2};
  }
  scene.R = options.R;
  const Eigen::Vector3d t = -options.R * options.center2;
  scene.t = t.norm() > 0 ? Eigen::Vector3d(t.normalized()) : t;

  std::mt19937 rng(options.seed);
  std::uniform_real_distribution<double> unit(0, 1);
  std::normal_distribution<double> noise(0, options.noise_px);
  auto project = [&](const Eigen::Vector3d& x, Eigen::Vector2d* pixel) {
    if (x.z() <= 0) return false;
    ProjectWithModel(scene.camera.model, scene.camera.params.data(), x.data(),
                     pixel->data());
    return pixel->x() >= 0 && pixel->x() < scene.camera.width &&
           pixel->y() >= 0 && pixel->y() < scene.camera.height;
  };
  auto add_noise = [&](Eigen::Vector2d p) {
    return Keypoint{static_cast<float>(p.x() + noise(rng)),
                    static_cast<float>(p.y() + noise(rng))};
  };
  while (static_cast<int>(scene.matches.size()) < options.num_points) {
    Eigen::Vector3d x1;
    if (options.shape == SceneShape::kVolume) {
      x1 = Eigen::Vector3d(-3 + 6 * unit(rng), -2 + 4 * unit(rng),
                           6 + 6 * unit(rng));
    } else {  // the plane z = 8 + 0.3 x - 0.2 y
      const double x = -3 + 6 * unit(rng), y = -2 + 4 * unit(rng);
      x1 = Eigen::Vector3d(x, y, 8 + 0.3 * x - 0.2 * y);
    }
    const Eigen::Vector3d x2 = options.R * x1 + t;
    Eigen::Vector2d p1, p2;
    if (!project(x1, &p1) || !project(x2, &p2)) continue;
    const bool outlier = unit(rng) < options.outlier_fraction;
    if (outlier) {
      p2 = Eigen::Vector2d(unit(rng) * scene.camera.width,
                           unit(rng) * scene.camera.height);
    }
    const uint32_t index = static_cast<uint32_t>(scene.matches.size());
    scene.keypoints1.push_back(add_noise(p1));
    scene.keypoints2.push_back(add_noise(p2));
    scene.matches.push_back({index, index});
    scene.is_inlier.push_back(!outlier);
  }
  return scene;
}

}  // namespace testing_data
}  // namespace vantage
