// Which refined intrinsics still describe a physical camera, at two
// resolutions: the bounds are ratios (focal over prior, the corner's
// magnification at radius half-diagonal / focal), so the same lens at any
// pixel count gets the same verdict.
#include "pipeline/sfm/camera_plausibility.h"

#include <gtest/gtest.h>

#include "datasets/synthetic_mapper_input.h"
#include "pipeline/sfm/model_builder.h"

namespace vantage {
namespace {

Camera SimpleRadial(int width, int height, double focal, double k) {
  Camera c;
  c.model = CameraModelId::kSimpleRadial;
  c.width = width;
  c.height = height;
  c.params = {focal, width / 2.0, height / 2.0, k};
  return c;
}

TEST(CameraPlausibility, SameLensSameVerdictAtTwoResolutions) {
  for (const auto& [w, h] : {std::pair{640, 480}, std::pair{4000, 3000}}) {
    const double prior = 1.2 * w;
    // The corner's radius in focal units: (half-diagonal / focal)^2.
    const double f = prior;
    const double r2 = (0.25 * w * w + 0.25 * h * h) / (f * f);
    // A wide zoom's barrel (10% at the corner) and a crop's focal length
    // (2.5x its guess): plausible.
    EXPECT_EQ(ImplausibleIntrinsics(SimpleRadial(w, h, f, -0.1 / r2), prior),
              "")
        << w;
    EXPECT_EQ(ImplausibleIntrinsics(SimpleRadial(w, h, 2.5 * f, 0), prior), "");
    // A distortion magnifying the corner 3.6x (x + 3 x^3 = 1 for the
    // corner's undistorted radius x: 1 + 9 x^2 there), or one folding so
    // that no ray reaches the corner.
    const std::string stretched =
        ImplausibleIntrinsics(SimpleRadial(w, h, f, 3.0 / r2), prior);
    EXPECT_NE(stretched.find("to 3.59x"), std::string::npos) << stretched;
    const std::string folded =
        ImplausibleIntrinsics(SimpleRadial(w, h, f, -0.25 / r2), prior);
    EXPECT_NE(folded.find("folds"), std::string::npos) << folded;
    // Focal lengths 31x and 0.05x their prior.
    const std::string far =
        ImplausibleIntrinsics(SimpleRadial(w, h, 31 * f, 0), prior);
    EXPECT_NE(far.find("31x its prior"), std::string::npos) << far;
    EXPECT_NE(ImplausibleIntrinsics(SimpleRadial(w, h, 0.05 * f, 0), prior),
              "");
  }
  // RADIAL with k1 < 0 < k2: fine at the corner (0.6x) but folding on the
  // way there (the magnification dips below zero near r^2 = 0.56).
  Camera radial;
  radial.model = CameraModelId::kRadial;
  radial.width = 1000;
  radial.height = 750;
  radial.params = {625, 500, 375, -1.3, 0.7};  // the corner at r_d = 1
  EXPECT_NE(ImplausibleIntrinsics(radial, 625), "");
  radial.params = {625, 500, 375, -0.05, 0.01};  // a mild barrel
  EXPECT_EQ(ImplausibleIntrinsics(radial, 625), "");
  // A pinhole camera has no distortion to judge, only its focal length.
  Camera pinhole;
  pinhole.model = CameraModelId::kPinhole;
  pinhole.width = 1000;
  pinhole.height = 800;
  pinhole.params = {1200, 1200, 500, 400};
  EXPECT_EQ(ImplausibleIntrinsics(pinhole, 1200), "");
  EXPECT_NE(ImplausibleIntrinsics(pinhole, 100), "");
}

// The mapper's use of it: an image that is the only one of its camera,
// whose camera an adjustment left folded, leaves the model with the
// reason, its features unlinked and its camera back at the prior; the
// other images stay.
TEST(CameraPlausibility, TheMapperTakesOutAnImageOfAFoldedOwnCamera) {
  SyntheticSceneOptions o;
  o.num_cameras = 6;  // one camera per image
  o.num_points = 1500;
  o.model = CameraModelId::kSimpleRadial;
  o.noise_px = 0.5;
  o.seed = 3;
  auto data = MakeSyntheticMapperInput(o, 0.0);
  for (auto& [id, known] : data.input.prior_focal_known) known = false;
  const TrackSet tracks = BuildTracks(data.input);
  std::set<ImageId> all;
  std::map<ImageId, Pose> truth;
  for (const auto& [id, image] : data.scene.truth.images()) {
    all.insert(id);
    truth[id] = image.pose;
  }
  const MapperOptions options;
  internal::ModelBuilder builder(data.input, tracks, all, options);
  builder.InitializeFromPoses(truth);
  ASSERT_EQ(builder.num_registered(), 6u);
  std::map<ImageId, std::string> why;
  EXPECT_EQ(builder.DeregisterImplausibleImages(&why), 0u);

  const ImageId bad = *std::next(all.begin(), 2);
  const CameraId camera = builder.reconstruction().image(bad).camera_id;
  builder.mutable_reconstruction().mutable_cameras().at(camera).params[3] =
      40;  // a magnification of tens at the corner
  EXPECT_EQ(builder.DeregisterImplausibleImages(&why), 1u);
  EXPECT_EQ(builder.num_registered(), 5u);
  const Image& image = builder.reconstruction().image(bad);
  EXPECT_FALSE(image.registered);
  for (const Observation& obs : image.observations) {
    EXPECT_FALSE(obs.HasPoint3D());
  }
  ASSERT_EQ(why.count(bad), 1u);
  EXPECT_NE(why[bad].find("magnifies the image"), std::string::npos)
      << why[bad];
  EXPECT_EQ(builder.reconstruction().camera(camera).params,
            data.input.cameras.at(camera).params);
}

}  // namespace
}  // namespace vantage
