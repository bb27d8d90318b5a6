// The PINHOLE camera of an undistorted image: COLMAP 3.8's rule, checked
// against what its image_undistorter chose for the same camera, and against
// what the rule promises (only valid pixels, or every source pixel).
#include "pipeline/undistort/undistorted_camera.h"

#include <gtest/gtest.h>

#include "pipeline/base/error.h"

namespace vantage {
namespace {

// The embedded sample's refined RADIAL camera with much stronger
// distortion (barrel), as in tools/check-undistort's stress case.
Camera StrongRadial() {
  Camera c;
  c.camera_id = 1;
  c.model = CameraModelId::kRadial;
  c.width = 1024;
  c.height = 683;
  c.params = {918.89243389216051, 506.10542306427067, 334.74849709038853, -0.12,
              0.04};
  return c;
}

void ExpectPinhole(const Camera& c, int width, int height,
                   std::vector<double> params) {
  EXPECT_EQ(c.model, CameraModelId::kPinhole);
  EXPECT_EQ(c.width, width);
  EXPECT_EQ(c.height, height);
  ASSERT_EQ(c.params.size(), 4u);
  for (int i = 0; i < 4; ++i) {
    EXPECT_NEAR(c.params[i], params[i], 1e-12 * std::abs(params[i])) << i;
  }
}

// COLMAP 3.8's image_undistorter on StrongRadial() chose these cameras
// (colmap image_undistorter --blank_pixels 0|1 [--max_image_size 700],
// model_converter to text): the same rule must give the same numbers.
TEST(UndistortedCamera, AgreesWithColmapsImageUndistorter) {
  UndistortOptions crop;
  crop.blank_pixels = 0;
  ExpectPinhole(UndistortedCamera(StrongRadial(), crop), 1059, 692,
                {918.89243389216051, 918.89243389216051, 523.40394826666272,
                 339.15953145907594});
  UndistortOptions full;
  full.blank_pixels = 1;
  ExpectPinhole(UndistortedCamera(StrongRadial(), full), 1078, 719,
                {918.89243389216051, 918.89243389216051, 532.79457623367557,
                 352.39263456513817});
  full.max_image_size = 700;
  ExpectPinhole(UndistortedCamera(StrongRadial(), full), 700, 467,
                {596.68339863127301, 596.83277695081915, 345.9705040478413,
                 228.88367224189088});
}

// Where the pinhole camera sees what `camera` sees at `pixel`.
Eigen::Vector2d Undistorted(const Camera& camera, const Camera& pinhole,
                            const Eigen::Vector2d& pixel) {
  const Eigen::Vector2d uv =
      PixelToNormalized(camera.model, camera.params.data(), pixel);
  return {pinhole.params[0] * uv.x() + pinhole.params[2],
          pinhole.params[1] * uv.y() + pinhole.params[3]};
}

TEST(UndistortedCamera, CropKeepsOnlyValidPixelsAndFullFrameKeepsAll) {
  const Camera camera = StrongRadial();
  UndistortOptions options;
  options.blank_pixels = 0;
  const Camera crop = UndistortedCamera(camera, options);
  options.blank_pixels = 1;
  const Camera full = UndistortedCamera(camera, options);
  // Every border pixel of the undistorted crop has a source: it projects
  // into the photo (to half a pixel, the rule's border pixel centres).
  const double w = camera.width, h = camera.height;
  for (int x = 0; x < crop.width; x += 7) {
    for (double y : {0.5, crop.height - 0.5}) {
      double pixel[2];
      const double ray[3] = {(x + 0.5 - crop.params[2]) / crop.params[0],
                             (y - crop.params[3]) / crop.params[1], 1};
      ProjectWithModel(camera.model, camera.params.data(), ray, pixel);
      EXPECT_GE(pixel[0], -0.5);
      EXPECT_LE(pixel[0], w + 0.5);
      EXPECT_GE(pixel[1], -0.5);
      EXPECT_LE(pixel[1], h + 0.5);
    }
  }
  // Every border pixel of the photo lands inside the full frame.
  for (int x = 0; x < camera.width; x += 7) {
    for (double y : {0.5, h - 0.5}) {
      const Eigen::Vector2d p = Undistorted(camera, full, {x + 0.5, y});
      EXPECT_GE(p.x(), -0.5);
      EXPECT_LE(p.x(), full.width + 0.5);
      EXPECT_GE(p.y(), -0.5);
      EXPECT_LE(p.y(), full.height + 0.5);
    }
  }
  EXPECT_LT(crop.width, full.width);
  EXPECT_LT(crop.height, full.height);
}

TEST(UndistortedCamera, CamerasWithoutDistortionKeepTheirSize) {
  Camera pinhole;
  pinhole.camera_id = 3;
  pinhole.model = CameraModelId::kPinhole;
  pinhole.width = 640;
  pinhole.height = 480;
  pinhole.params = {500, 510, 320.5, 240.25};
  ExpectPinhole(UndistortedCamera(pinhole, {}), 640, 480,
                {500, 510, 320.5, 240.25});
  Camera radial0 = pinhole;
  radial0.model = CameraModelId::kSimpleRadial;
  radial0.params = {500, 320.5, 240.25, 0.0};
  EXPECT_TRUE(IsUndistorted(radial0));
  ExpectPinhole(UndistortedCamera(radial0, {}), 640, 480,
                {500, 500, 320.5, 240.25});
  // Only the size limit changes them, rounded as COLMAP's Rescale.
  UndistortOptions small;
  small.max_image_size = 320;
  ExpectPinhole(UndistortedCamera(pinhole, small), 320, 240,
                {250, 255, 160.25, 120.125});
}

TEST(UndistortedCamera, RefusesBadOptionsAndCamerasWithoutImages) {
  UndistortOptions o;
  EXPECT_EQ(o.Check(), "");
  o.blank_pixels = 1.5;
  EXPECT_NE(o.Check(), "");
  o = {};
  o.min_scale = 3;
  EXPECT_NE(o.Check(), "");
  o = {};
  o.max_image_size = -1;
  EXPECT_NE(o.Check(), "");
  Camera bal;
  bal.model = CameraModelId::kBal;
  bal.params = {500, 0, 0};
  EXPECT_THROW(UndistortedCamera(bal, {}), InputError);
  Camera no_size = StrongRadial();
  no_size.width = 0;
  EXPECT_THROW(UndistortedCamera(no_size, {}), InputError);
}

}  // namespace
}  // namespace vantage
