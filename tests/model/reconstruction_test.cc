#include "pipeline/model/reconstruction.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

namespace vantage {
namespace {

TEST(CameraModel, NamesAndParameterOrdersFollowColmap) {
  EXPECT_EQ(std::string(ModelInfo(CameraModelId::kPinhole).param_names),
            "fx,fy,cx,cy");
  EXPECT_EQ(std::string(ModelInfo(CameraModelId::kSimpleRadial).param_names),
            "f,cx,cy,k");
  EXPECT_EQ(std::string(ModelInfo(CameraModelId::kRadial).param_names),
            "f,cx,cy,k1,k2");
  for (CameraModelId id : AllCameraModels()) {
    EXPECT_EQ(ModelFromName(ModelInfo(id).name), id);
  }
  EXPECT_FALSE(ModelFromName("OPENCV_FISHEYE_X").has_value());
}

TEST(CameraModel, BalLooksDownNegativeZWithOriginAtCentre) {
  const double params[] = {500, 0, 0};
  const double p[] = {1, -2, -4};  // in front of a BAL camera
  double pixel[2];
  ProjectWithModel(CameraModelId::kBal, params, p, pixel);
  EXPECT_DOUBLE_EQ(pixel[0], 500 * 0.25);
  EXPECT_DOUBLE_EQ(pixel[1], 500 * -0.5);
}

TEST(Pose, CenterAndApplyAgree) {
  const Eigen::Matrix3d r =
      Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized())
          .toRotationMatrix();
  const Eigen::Vector3d t(0.5, -1, 2);
  const Pose pose = Pose::FromRotationTranslation(r, t);
  EXPECT_TRUE(pose.Rotation().isApprox(r, 1e-12));
  EXPECT_LT(pose.Apply(pose.Center()).norm(), 1e-12);
}

TEST(Reconstruction, ObservationsAndTracksStayConsistent) {
  Reconstruction rec;
  Camera cam;
  cam.params = {100, 100, 50, 50};
  const CameraId c = rec.AddCamera(cam);
  Image image;
  image.camera_id = c;
  const ImageId i1 = rec.AddImage(image);
  const ImageId i2 = rec.AddImage(image);
  EXPECT_NE(i1, i2);
  Point3D point;
  point.xyz = Eigen::Vector3d(0, 0, 10);
  const Point3DId p = rec.AddPoint(point);
  rec.AddObservation(i1, Eigen::Vector2d(50, 50), p);
  rec.AddObservation(i2, Eigen::Vector2d(51, 50), p);
  ASSERT_EQ(rec.point(p).track.size(), 2u);
  EXPECT_EQ(rec.point(p).track[1].image_id, i2);
  EXPECT_EQ(rec.NumObservations(), 2u);
  // Identity poses: the point projects to the principal point.
  EXPECT_NEAR(rec.RmsReprojectionError(), std::sqrt(0.5), 1e-12);
  EXPECT_THROW(rec.AddImage(Image{0, "x", 99, {}, true, {}}),
               std::invalid_argument);
}

}  // namespace
}  // namespace vantage
