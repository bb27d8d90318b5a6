// Cloud-to-cloud distances, with and without the camera alignment.
#include "tools/inspect/cloud_comparison.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "datasets/synthetic_scene.h"
#include "pipeline/base/error.h"

namespace vantage {
namespace {

PointCloud Line(int n, float step, float y) {
  PointCloud cloud;
  for (int i = 0; i < n; ++i) cloud.xyz.emplace_back(i * step, y, 0);
  return cloud;
}

TEST(CloudComparison, DistancesBothWays) {
  // A line and a parallel line 0.25 away, with 10 extra points 3 away from
  // the first: PATH -> OTHER is 0.25 for most, 3 for the extra points;
  // OTHER -> PATH is 0.25 everywhere.
  PointCloud path = Line(90, 0.1f, 0);
  for (int i = 0; i < 10; ++i) path.xyz.emplace_back(i * 0.1f, 3.25f, 0);
  const PointCloud other = Line(90, 0.1f, 0.25f);
  const CloudComparison c =
      CompareClouds(path, nullptr, other, nullptr, CloudAlignment::kNone, 2);
  EXPECT_EQ(c.path_to_other.points, 100u);
  EXPECT_FLOAT_EQ(c.path_to_other.median, 0.25f);
  EXPECT_FLOAT_EQ(c.path_to_other.max, 3.0f);
  EXPECT_FLOAT_EQ(c.path_to_other.p90, 0.25f);  // rank 89 of 0..99
  EXPECT_NEAR(c.path_to_other.mean, (90 * 0.25 + 10 * 3.0) / 100, 1e-6);
  EXPECT_EQ(c.other_to_path.points, 90u);
  EXPECT_FLOAT_EQ(c.other_to_path.max, 0.25f);
  EXPECT_FALSE(c.cameras.has_value());
}

TEST(CloudComparison, CameraAlignmentUndoesASimilarity) {
  SyntheticSceneOptions o;
  o.num_cameras = 8;
  o.num_points = 300;
  o.model = CameraModelId::kPinhole;
  const Reconstruction a = SynthesizeScene(o).truth;
  // b is a in another frame: x_b = s R x_a + t.
  const double s = 2.5;
  const Eigen::Matrix3d r =
      Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).matrix();
  const Eigen::Vector3d t(10, -4, 7);
  Reconstruction b = a;
  for (auto& [id, point] : b.mutable_points()) {
    point.xyz = s * r * point.xyz + t;
  }
  for (auto& [id, image] : b.mutable_images()) {
    // Camera centre moves like a point, orientation by R^T.
    const Eigen::Vector3d centre = s * r * image.pose.Center() + t;
    const Eigen::Matrix3d rotation = image.pose.Rotation() * r.transpose();
    image.pose = Pose::FromRotationTranslation(rotation, -rotation * centre);
  }
  const PointCloud cloud_a = CloudFromReconstruction(a);
  const PointCloud cloud_b = CloudFromReconstruction(b);

  const CloudComparison aligned =
      CompareClouds(cloud_a, &a, cloud_b, &b, CloudAlignment::kCameras, 2);
  ASSERT_TRUE(aligned.cameras.has_value());
  EXPECT_EQ(aligned.cameras->matched_images, 8u);
  EXPECT_NEAR(aligned.cameras->scale, s, 1e-6);
  EXPECT_LT(aligned.cameras->max_rotation_deg, 1e-4);
  EXPECT_LT(aligned.path_to_other.max, 1e-3);
  EXPECT_LT(aligned.other_to_path.max, 1e-3);

  const CloudComparison raw =
      CompareClouds(cloud_a, &a, cloud_b, &b, CloudAlignment::kNone, 2);
  EXPECT_GT(raw.path_to_other.median, 1.0);
}

TEST(CloudComparison, CameraAlignmentNeedsTwoReconstructions) {
  const PointCloud cloud = Line(10, 1, 0);
  EXPECT_THROW(CompareClouds(cloud, nullptr, cloud, nullptr,
                             CloudAlignment::kCameras, 1),
               InputError);
  Reconstruction empty;
  EXPECT_THROW(
      CompareClouds(cloud, &empty, cloud, &empty, CloudAlignment::kCameras, 1),
      InputError);
  EXPECT_THROW(ParseCloudAlignment("icp"), InputError);
  EXPECT_EQ(ParseCloudAlignment("cameras"), CloudAlignment::kCameras);
}

}  // namespace
}  // namespace vantage
