// Two-view initialisation from the essential matrix on synthetic truth: the
// relative pose it recovers, the points it triangulates, and the pairs it
// must refuse.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <vector>

#include "datasets/synthetic_mapper_input.h"
#include "pipeline/sfm/model_builder.h"

namespace vantage {
namespace {

SyntheticSceneOptions TwoViews(double baseline) {
  SyntheticSceneOptions o;
  o.num_cameras = 2;
  o.num_points = 800;
  o.model = CameraModelId::kPinhole;
  o.noise_px = 0.5;
  o.camera_spacing = baseline;
  o.seed = 4;
  return o;
}

double AngleDeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const double c = a.dot(b) / (a.norm() * b.norm());
  return std::acos(std::clamp(c, -1.0, 1.0)) * 180 / M_PI;
}

// Rotation and translation of camera 2 relative to camera 1.
std::pair<Eigen::Matrix3d, Eigen::Vector3d> Relative(const Pose& p1,
                                                     const Pose& p2) {
  const Eigen::Matrix3d r = p2.Rotation() * p1.Rotation().transpose();
  return {r, p2.Translation() - r * p1.Translation()};
}

TEST(InitialPair, EssentialMatrixRecoversTheTrueRelativePose) {
  // 5% wrong matches on top of 0.5 px noise (each wrong match also merges
  // two true tracks, which the track builder then splits).
  const auto data = MakeSyntheticMapperInput(TwoViews(3.0), 0.05);
  const TrackSet tracks = BuildTracks(data.input);
  const MapperOptions options;
  internal::ModelBuilder builder(data.input, tracks, {1, 2}, options);
  std::string why;
  ASSERT_TRUE(builder.Initialize(&why)) << why;
  const Reconstruction& rec = builder.reconstruction();
  ASSERT_EQ(builder.num_registered(), 2u);

  const auto [r_est, t_est] = Relative(rec.image(1).pose, rec.image(2).pose);
  const auto [r_true, t_true] =
      Relative(data.scene.truth.image(1).pose, data.scene.truth.image(2).pose);
  const double rotation_error_deg =
      Eigen::AngleAxisd(r_est * r_true.transpose()).angle() * 180 / M_PI;
  const double direction_error_deg = AngleDeg(t_est, t_true);
  std::cout << "rotation error " << rotation_error_deg
            << " deg, translation direction error " << direction_error_deg
            << " deg, " << rec.points().size() << " points of "
            << data.input.pairs[0].geometry.inlier_matches.size()
            << " matches\n";
  EXPECT_LT(rotation_error_deg, 0.05);
  EXPECT_LT(direction_error_deg, 0.5);
  // Most true correspondences become points, the wrong ones do not: every
  // point reprojects within the noise.
  ASSERT_EQ(data.input.pairs.size(), 1u);
  const size_t true_matches = static_cast<size_t>(
      data.input.pairs[0].geometry.inlier_matches.size() / 1.05);
  EXPECT_GT(rec.points().size(), 0.8 * true_matches);
  EXPECT_LT(rec.RmsReprojectionError(), 1.0);
  // The points lie where the truth has them, once the estimate (in camera
  // 1's frame, baseline of unknown length) is scaled and moved into the
  // truth's world frame. The synthetic keypoints keep the truth's
  // observation order, so a feature names its true point.
  const double scale = t_true.norm() / t_est.norm();
  const Pose& truth1 = data.scene.truth.image(1).pose;
  std::vector<double> errors;
  for (const auto& [id, point] : rec.points()) {
    const TrackElement& el = point.track.front();
    const Point3DId truth_id = data.scene.truth.image(el.image_id)
                                   .observations[el.point2d_idx]
                                   .point3d_id;
    const Eigen::Vector3d world = truth1.Rotation().transpose() *
                                  (scale * point.xyz - truth1.Translation());
    const Eigen::Vector3d& true_xyz = data.scene.truth.point(truth_id).xyz;
    errors.push_back((world - true_xyz).norm() /
                     (true_xyz - truth1.Center()).norm());
  }
  std::nth_element(errors.begin(), errors.begin() + errors.size() / 2,
                   errors.end());
  EXPECT_LT(errors[errors.size() / 2], 0.005);  // of the point's depth
}

TEST(InitialPair, ATinyBaselineIsRefusedWithTheReason) {
  // 1 cm between cameras looking at points 5-30 m away: rays nearly
  // parallel, depths unknowable.
  const auto data = MakeSyntheticMapperInput(TwoViews(0.01), 0.0);
  const TrackSet tracks = BuildTracks(data.input);
  const MapperOptions options;
  internal::ModelBuilder builder(data.input, tracks, {1, 2}, options);
  std::string why;
  EXPECT_FALSE(builder.Initialize(&why));
  EXPECT_EQ(builder.num_registered(), 0u);
  EXPECT_TRUE(builder.reconstruction().points().empty());
  EXPECT_NE(why.find("no initial pair worked"), std::string::npos) << why;
}

}  // namespace
}  // namespace vantage
