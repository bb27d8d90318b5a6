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

namespace vantage {
namespace {

TEST(CameraModel, PixelToNormalizedInvertsProjection) {
  const std::vector<std::pair<CameraModelId, std::vector<double>>> cameras = {
      {CameraModelId::kPinhole, {800, 820, 512, 384}},
      {CameraModelId::kSimpleRadial, {800, 512, 384, -0.12}},
      {CameraModelId::kRadial, {800, 512, 384, -0.1, 0.02}},
      {CameraModelId::kBal, {800, -0.1, 0.02}},
  };
  for (const auto& [model, params] : cameras) {
    for (double x : {-0.4, 0.0, 0.3}) {
      for (double y : {-0.3, 0.1, 0.35}) {
        const double z = LooksDownPositiveZ(model) ? 1.0 : -1.0;
        const double p[3] = {x * z, y * z, z};
        Eigen::Vector2d pixel;
        ProjectWithModel(model, params.data(), p, pixel.data());
        const Eigen::Vector2d uv =
            PixelToNormalized(model, params.data(), pixel);
        // (x/z, y/z) of the camera-frame point, for either z convention.
        EXPECT_NEAR(uv.x(), x, 1e-10) << ModelInfo(model).name;
        EXPECT_NEAR(uv.y(), y, 1e-10) << ModelInfo(model).name;
      }
    }
  }
}

}  // namespace
}  // namespace vantage

namespace vantage {
namespace {

// A pinhole camera (f 100, principal point (50, 50)) and `count` images
// at the identity pose, each with `features` features none triangulated.
std::vector<ImageId> AddIdentityImages(Reconstruction* rec, int count,
                                       size_t features) {
  Camera cam;
  cam.params = {100, 100, 50, 50};
  const CameraId c = rec->AddCamera(cam);
  std::vector<ImageId> ids;
  for (int i = 0; i < count; ++i) {
    Image image;
    image.camera_id = c;
    image.observations.resize(features);
    ids.push_back(rec->AddImage(image));
  }
  return ids;
}

TEST(Reconstruction, TrackElementsLinkAndUnlinkFeatures) {
  Reconstruction rec;
  const std::vector<ImageId> ids = AddIdentityImages(&rec, 3, 5);
  const Point3DId p = rec.AddPoint(Point3D{});
  for (ImageId id : ids) rec.AddTrackElement(p, id, 2);
  EXPECT_EQ(rec.NumObservations(), 3u);
  EXPECT_EQ(rec.image(ids[0]).observations[2].point3d_id, p);
  EXPECT_THROW(rec.AddTrackElement(p, ids[0], 2), std::invalid_argument);
  EXPECT_FALSE(rec.DeleteTrackElement(ids[0], 2));  // two left: kept
  EXPECT_FALSE(rec.image(ids[0]).observations[2].HasPoint3D());
  EXPECT_TRUE(rec.DeleteTrackElement(ids[1], 2));  // one left: deleted
  EXPECT_EQ(rec.points().count(p), 0u);
  EXPECT_FALSE(rec.image(ids[2]).observations[2].HasPoint3D());
  // Ids are not reused after a deletion.
  EXPECT_GT(rec.AddPoint(Point3D{}), p);
}

// Two points seen by identity-pose cameras: one over a two-image track
// with errors 1 and 1 px, one over four images with errors 3 px each.
// COLMAP's figure is the mean of the point means, (1 + 3) / 2 = 2 px; the
// per-observation mean is (2 * 1 + 4 * 3) / 6 = 2.33 px.
TEST(Reconstruction, MeanPointErrorWeighsEveryPointTheSame) {
  Reconstruction rec;
  const std::vector<ImageId> ids = AddIdentityImages(&rec, 4, 0);
  Point3D point;
  point.xyz = Eigen::Vector3d(0, 0, 10);  // projects to (50, 50)
  const Point3DId short_track = rec.AddPoint(point);
  const Point3DId long_track = rec.AddPoint(point);
  for (int i = 0; i < 2; ++i) {
    rec.AddObservation(ids[i], Eigen::Vector2d(51, 50), short_track);
  }
  for (int i = 0; i < 4; ++i) {
    rec.AddObservation(ids[i], Eigen::Vector2d(50, 53), long_track);
  }
  EXPECT_NEAR(rec.MeanPointReprojectionError(), 2.0, 1e-12);
  // An unregistered image's observation counts in neither.
  rec.mutable_images().at(ids[3]).registered = false;
  EXPECT_NEAR(rec.MeanPointReprojectionError(), 2.0, 1e-12);
  EXPECT_NEAR(rec.RmsReprojectionError(), std::sqrt((2 + 3 * 9) / 5.0), 1e-12);
}

}  // namespace
}  // namespace vantage
