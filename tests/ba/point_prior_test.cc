// Position priors on points (BundleAdjustmentConfig::point_priors): with
// the gauge left free, three priors place a whole scene that starts in
// another scale and place, and a native request runs on Ceres (the
// native Schur elimination carries no prior terms).
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "ba/bundle_adjustment.h"
#include "datasets/synthetic_scene.h"

namespace vantage {
namespace {

TEST(PointPriors, ThreePriorsPlaceAFreeGaugeSceneWhereTheySay) {
  SyntheticSceneOptions o;
  o.num_cameras = 10;
  o.num_points = 600;
  o.model = CameraModelId::kPinhole;
  o.corner_distortion_px = 0;
  o.noise_px = 0;
  o.seed = 4;
  const SyntheticScene scene = SynthesizeScene(o);
  // The truth 2% too large and 5 cm off: priors at the true positions of
  // three far-apart points pull it back.
  Reconstruction model = scene.truth;
  for (auto& [id, image] : model.mutable_images()) {
    const Eigen::Vector3d c =
        1.02 * image.pose.Center() + Eigen::Vector3d(0.05, -0.03, 0.02);
    const Eigen::Matrix3d r = image.pose.Rotation();
    image.pose = Pose::FromRotationTranslation(r, -r * c);
  }
  for (auto& [id, point] : model.mutable_points()) {
    point.xyz = 1.02 * point.xyz + Eigen::Vector3d(0.05, -0.03, 0.02);
  }
  BundleAdjustmentConfig config;
  config.gauge = GaugeFixing::kNone;
  const auto& points = scene.truth.points();
  std::vector<Point3DId> ids;
  for (const auto& [id, p] : points) ids.push_back(id);
  for (Point3DId id : {ids.front(), ids[ids.size() / 2], ids.back()}) {
    config.point_priors[id] = {points.at(id).xyz, 0.001};
  }
  BundleAdjustmentOptions options;  // native requested
  options.refine_intrinsics = IntrinsicsRefinement::kNone;
  options.max_iterations = 100;
  options.function_tolerance = 1e-12;
  const BundleAdjustmentSummary summary = AdjustBundle(config, options, &model);
  EXPECT_EQ(summary.backend, "ceres");
  ASSERT_TRUE(summary.usable);
  EXPECT_LT(summary.final_rms_px, 1e-3);  // pixel residuals only
  double worst = 0;
  for (const auto& [id, image] : model.images()) {
    worst = std::max(
        worst,
        (image.pose.Center() - scene.truth.image(id).pose.Center()).norm());
  }
  EXPECT_LT(worst, 1e-3);
}

}  // namespace
}  // namespace vantage
