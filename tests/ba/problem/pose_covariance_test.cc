// Pose uncertainty from sigma^2 (J^T J)^-1 through the Schur complement:
// checked against ceres::Covariance, and against intuition (a camera that
// sees only nearly collinear points is far less certain).
#include <ceres/ceres.h>
#include <gtest/gtest.h>

#include <random>

#include "ba/bundle_adjustment.h"
#include "ba/problem/reprojection_cost.h"

namespace vantage {
namespace {

constexpr double kNoise = 0.5;

Pose LookAt(const Eigen::Vector3d& center, const Eigen::Vector3d& target) {
  const Eigen::Vector3d z = (target - center).normalized();
  const Eigen::Vector3d x = Eigen::Vector3d::UnitY().cross(z).normalized();
  const Eigen::Vector3d y = z.cross(x);
  Eigen::Matrix3d r;
  r.row(0) = x;
  r.row(1) = y;
  r.row(2) = z;
  return Pose::FromRotationTranslation(r, -r * center);
}

// Eight cameras on a ring around a cloud and a nearly straight row of
// points; the last camera sees only the row.
struct Scene {
  Reconstruction reconstruction;
  ImageId line_camera = 0;
};

Scene MakeScene() {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1, 1);
  std::normal_distribution<double> noise(0, kNoise);
  Scene scene;
  Reconstruction& r = scene.reconstruction;
  Camera camera;
  camera.model = CameraModelId::kPinhole;
  camera.width = 1000;
  camera.height = 1000;
  camera.params = {900, 900, 500, 500};
  const CameraId cam = r.AddCamera(camera);

  std::vector<Point3DId> cloud, row;
  for (int i = 0; i < 300; ++i) {
    Point3D p;
    p.xyz = Eigen::Vector3d(2 * u(rng), 2 * u(rng), u(rng));
    cloud.push_back(r.AddPoint(p));
  }
  for (int i = 0; i < 40; ++i) {
    const double s = i / 39.0;
    Point3D p;
    p.xyz = Eigen::Vector3d(-2 + 4 * s, -1 + 2 * s, 0.5 - s) +
            0.02 * Eigen::Vector3d(u(rng), u(rng), u(rng));
    row.push_back(r.AddPoint(p));
  }
  const int num_images = 8;
  for (int k = 0; k < num_images; ++k) {
    const double a = 2 * M_PI * k / num_images;
    Image image;
    image.camera_id = cam;
    image.name = "ring_" + std::to_string(k);
    image.pose = LookAt(10 * Eigen::Vector3d(std::cos(a), 0.3, std::sin(a)),
                        Eigen::Vector3d::Zero());
    const ImageId id = r.AddImage(image);
    const bool sees_only_row = k == num_images - 1;
    if (sees_only_row) scene.line_camera = id;
    std::vector<Point3DId> visible = row;
    if (!sees_only_row)
      visible.insert(visible.end(), cloud.begin(), cloud.end());
    for (Point3DId pid : visible) {
      auto pixel = r.Project(r.image(id), r.point(pid).xyz);
      if (!pixel) continue;
      r.AddObservation(id, *pixel + Eigen::Vector2d(noise(rng), noise(rng)),
                       pid);
    }
  }
  return scene;
}

BundleAdjustmentOptions CovarianceOptions() {
  BundleAdjustmentOptions o;
  o.refine_intrinsics = IntrinsicsRefinement::kNone;
  o.loss = LossType::kSquared;
  o.compute_covariance = true;
  o.function_tolerance = 1e-12;
  return o;
}

BundleAdjustmentConfig GaugeFixed() {
  BundleAdjustmentConfig c;
  c.gauge = GaugeFixing::kFirstImageAndScale;
  return c;
}

TEST(PoseCovariance, NearlyCollinearPointsGiveALargerUncertainty) {
  Scene scene = MakeScene();
  const BundleAdjustmentSummary s =
      AdjustBundle(GaugeFixed(), CovarianceOptions(), &scene.reconstruction);
  ASSERT_TRUE(s.usable);
  // The noise level is recovered from the residuals.
  EXPECT_NEAR(std::sqrt(s.sigma2), kNoise, 0.1 * kNoise);

  std::vector<double> positions, rotations;
  for (const auto& [id, u] : s.uncertainty) {
    if (id == scene.line_camera || u.position_std == 0) continue;  // gauge
    positions.push_back(u.position_std);
    rotations.push_back(u.rotation_std_deg);
  }
  ASSERT_GE(positions.size(), 5u);
  const double worst_position =
      *std::max_element(positions.begin(), positions.end());
  const double worst_rotation =
      *std::max_element(rotations.begin(), rotations.end());
  const PoseUncertainty& line = s.uncertainty.at(scene.line_camera);
  std::cout << "well-surrounded cameras: position std <= " << worst_position
            << ", rotation std <= " << worst_rotation
            << " deg; collinear-view camera: " << line.position_std << ", "
            << line.rotation_std_deg << " deg\n";
  EXPECT_GT(line.position_std, 5 * worst_position);
  EXPECT_GT(line.rotation_std_deg, 5 * worst_rotation);
  // The first image holds the gauge: zero uncertainty by construction.
  EXPECT_EQ(s.uncertainty.begin()->second.position_std, 0.0);
}

TEST(PoseCovariance, MatchesCeresCovariance) {
  Scene scene = MakeScene();
  BundleAdjustmentSummary s =
      AdjustBundle(GaugeFixed(), CovarianceOptions(), &scene.reconstruction);
  ASSERT_TRUE(s.usable);

  // The same problem by hand, with the same gauge, for ceres::Covariance.
  Reconstruction& r = scene.reconstruction;
  ceres::Problem problem;
  std::vector<double*> poses;
  Camera& camera = r.mutable_cameras().begin()->second;
  for (auto& [id, image] : r.mutable_images()) {
    for (const Observation& obs : image.observations) {
      problem.AddResidualBlock(
          CreateReprojectionCost(camera.model, CostLayout::kSplit, obs.xy),
          nullptr, image.pose.params.data(), camera.params.data(),
          r.mutable_points().at(obs.point3d_id).xyz.data());
    }
    poses.push_back(image.pose.params.data());
  }
  problem.SetParameterBlockConstant(camera.params.data());
  problem.SetParameterBlockConstant(poses[0]);
  int largest = 3;
  for (int i = 4; i < 6; ++i) {
    if (std::abs(poses[1][i]) > std::abs(poses[1][largest])) largest = i;
  }
  problem.SetManifold(poses[1], new ceres::SubsetManifold(6, {largest}));

  ceres::Covariance::Options options;
  options.algorithm_type = ceres::SPARSE_QR;
  ceres::Covariance covariance(options);
  std::vector<std::pair<const double*, const double*>> blocks;
  for (size_t i = 2; i < poses.size(); ++i)
    blocks.emplace_back(poses[i], poses[i]);
  ASSERT_TRUE(covariance.Compute(blocks, &problem));

  auto image = r.images().begin();
  std::advance(image, 2);
  for (size_t i = 2; i < poses.size(); ++i, ++image) {
    double expected[36];
    covariance.GetCovarianceBlock(poses[i], poses[i], expected);
    const auto& ours = s.uncertainty.at(image->first).pose_covariance;
    for (int a = 0; a < 6; ++a) {
      for (int b = 0; b < 6; ++b) {
        const double e = expected[a * 6 + b] * s.sigma2;
        EXPECT_NEAR(ours(a, b), e, 1e-6 * std::abs(ours(a, a)) + 1e-15)
            << "image " << image->first << " (" << a << "," << b << ")";
      }
    }
  }
}

}  // namespace
}  // namespace vantage
