#include "pipeline/stages/camera_prior.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

namespace vantage {
namespace {

TEST(FocalFromExif, PrefersAKnownSensorToThe35mmEquivalent) {
  ExifInfo exif;
  exif.focal_length_35mm = 28;
  exif.focal_length_mm = 5.8;
  exif.make = "EASTMAN KODAK COMPANY";
  exif.model = "KODAK Z612 ZOOM DIGITAL CAMERA";
  const FocalPrior table = FocalFromExif(exif, 2832, 2128);
  EXPECT_DOUBLE_EQ(table.focal_px, 5.8 / 5.75 * 2832);
  EXPECT_EQ(table.source, "exif-sensor-table");

  exif.model = "SOME UNKNOWN CAMERA";
  const FocalPrior f35 = FocalFromExif(exif, 2832, 2128);
  EXPECT_DOUBLE_EQ(f35.focal_px, 28.0 / 36.0 * 2832);
  EXPECT_TRUE(f35.known);
  EXPECT_EQ(f35.source, "exif-35mm");
}

TEST(FocalFromExif, UsesTheSensorTableThenGuesses) {
  ExifInfo exif;
  exif.focal_length_mm = 5.8;
  exif.make = "EASTMAN KODAK COMPANY";
  exif.model = "KODAK Z612 ZOOM DIGITAL CAMERA";
  EXPECT_EQ(SensorWidthMm(exif.make, exif.model), 5.75);
  const FocalPrior table = FocalFromExif(exif, 2128, 2832);  // portrait
  EXPECT_DOUBLE_EQ(table.focal_px, 5.8 / 5.75 * 2832);
  EXPECT_TRUE(table.known);

  exif.model = "SOME UNKNOWN CAMERA";
  const FocalPrior guess = FocalFromExif(exif, 2832, 2128);
  EXPECT_DOUBLE_EQ(guess.focal_px, 1.2 * 2832);
  EXPECT_FALSE(guess.known);
  EXPECT_FALSE(FocalFromExif(ExifInfo(), 640, 480).known);
}

TEST(FocalFromExif, SceauxCastleEXIFLandsNearItsCalibration) {
  const std::string dir =
      std::string(VANTAGE_SHARED_DATASETS) + "/sceaux-castle";
  if (!std::filesystem::exists(dir + "/images/100_7100.JPG")) {
    GTEST_SKIP() << dir << " not found; skipping";
  }
  ExifInfo exif = ReadExif(dir + "/images/100_7100.JPG");
  ASSERT_TRUE(exif.present);
  std::ifstream k_file(dir + "/K.txt");
  double k_focal = 0;
  k_file >> k_focal;
  const FocalPrior f = FocalFromExif(exif, 2832, 2128);
  EXPECT_EQ(f.source, "exif-sensor-table");
  EXPECT_TRUE(f.known);
  EXPECT_NEAR(f.focal_px, k_focal, 0.015 * k_focal);
  // Its 35 mm equivalent alone is a coarser prior (35 mm -> 5.3% short),
  // which is why the table comes first.
  ASSERT_GT(exif.focal_length_35mm, 0);
  exif.focal_length_mm = 0;
  const FocalPrior f35 = FocalFromExif(exif, 2832, 2128);
  EXPECT_EQ(f35.source, "exif-35mm");
  EXPECT_GT(std::abs(f35.focal_px - k_focal), std::abs(f.focal_px - k_focal));
}

TEST(MakeCamera, IntrinsicsGiveOneKnownPinholeCamera) {
  CameraOptions options;
  options.intrinsics = std::array<double, 4>{1000, 1001, 400, 300};
  options.model = CameraModelId::kPinhole;
  EXPECT_EQ(options.Check(), "");
  ImageInfo a;
  a.width = 800;
  a.height = 600;
  a.exif.model = "A";
  ImageInfo b = a;
  b.exif.model = "B";
  EXPECT_EQ(CameraGroupingKey(options, a), CameraGroupingKey(options, b));
  const WorkspaceCamera c = MakeCamera(options, a, 7);
  EXPECT_EQ(c.camera.camera_id, 7u);
  EXPECT_EQ(c.camera.model, CameraModelId::kPinhole);
  EXPECT_EQ(c.camera.params, (std::vector<double>{1000, 1001, 400, 300}));
  EXPECT_TRUE(c.prior_focal_length);

  options.model = CameraModelId::kRadial;
  EXPECT_NE(options.Check().find("conflicts"), std::string::npos);
}

TEST(MakeCamera, ExifCamerasAreCentredAndGroupedByCameraAndSize) {
  CameraOptions options;  // SIMPLE_RADIAL
  ImageInfo a;
  a.width = 3000;
  a.height = 2000;
  ImageInfo b = a;
  b.width = 2000;
  b.height = 3000;
  EXPECT_NE(CameraGroupingKey(options, a), CameraGroupingKey(options, b));
  const WorkspaceCamera c = MakeCamera(options, a, 1);
  EXPECT_EQ(c.camera.model, CameraModelId::kSimpleRadial);
  EXPECT_EQ(c.camera.params, (std::vector<double>{3600, 1500, 1000, 0}));
  EXPECT_FALSE(c.prior_focal_length);
  options.single_camera = true;
  EXPECT_EQ(CameraGroupingKey(options, a), CameraGroupingKey(options, b));
}

TEST(MakeCamera, AFolderDecidesWhetherImagesWithoutExifShareACamera) {
  ExifInfo none;
  none.header_width = 1024;
  none.header_height = 768;
  // All without EXIF, one size: a stripped set from one camera.
  EXPECT_FALSE(ExiflessImagesPerImage({none, none, none}));
  // Several sizes: nothing says they share a lens.
  ExifInfo other = none;
  other.header_width = 800;
  EXPECT_TRUE(ExiflessImagesPerImage({none, other, none}));
  // Mixed with photos that name their camera (internet photos).
  ExifInfo canon = none;
  canon.make = "Canon";
  EXPECT_TRUE(ExiflessImagesPerImage({none, canon}));
}

TEST(MakeCamera, ImagesWhoseExifNamesNoCameraGetOneEach) {
  CameraOptions options;
  ImageInfo a;
  a.name = "a.jpg";
  a.width = 1024;
  a.height = 768;
  ImageInfo b = a;
  b.name = "b.jpg";
  // Same size, nothing else known: shared, unless the folder says
  // otherwise.
  EXPECT_EQ(CameraGroupingKey(options, a), CameraGroupingKey(options, b));
  options.exifless_per_image = true;
  EXPECT_NE(CameraGroupingKey(options, a), CameraGroupingKey(options, b));
  // The same EXIF camera and focal length: shared.
  a.exif.make = b.exif.make = "Canon";
  a.exif.model = b.exif.model = "PowerShot A10";
  a.exif.focal_length_mm = b.exif.focal_length_mm = 5.4;
  EXPECT_EQ(CameraGroupingKey(options, a), CameraGroupingKey(options, b));
  // A focal length alone (a phone without make and model) also groups.
  a.exif = b.exif = ExifInfo();
  a.exif.focal_length_mm = b.exif.focal_length_mm = 4.3;
  EXPECT_EQ(CameraGroupingKey(options, a), CameraGroupingKey(options, b));
  // --single-camera still forces one.
  a.exif = b.exif = ExifInfo();
  options.single_camera = true;
  EXPECT_EQ(CameraGroupingKey(options, a), CameraGroupingKey(options, b));
}

}  // namespace
}  // namespace vantage
