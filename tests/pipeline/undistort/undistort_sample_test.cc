// `vantage undistort` on the embedded sample's model (fountain-P11 at
// 1024 px, RADIAL, every intrinsic refined: the sample_radial_model
// fixture): every point reprojects as well as before, and, when COLMAP 3.8
// is installed, its image_undistorter chooses the same cameras and moves
// the features to the same places.
#include <gtest/gtest.h>

#include <filesystem>
#include <regex>

#include "io/models/colmap_model.h"
#include "pipeline/sfm/reconstruction_report.h"
#include "tests/pipeline/undistort/colmap_runner.h"
#include "tests/support/vantage_cli.h"

namespace vantage {
namespace {

namespace fs = std::filesystem;

const fs::path kImages =
    fs::path(VANTAGE_SOURCE_DIR) / "datasets/sample/fountain-P11/images";

class UndistortSample : public ::testing::Test {
 protected:
  void SetUp() override {
    model_ = fs::path(VANTAGE_SAMPLE_MODEL);
    if (!fs::exists(model_ / "sparse/cameras.txt")) {
      GTEST_SKIP() << model_
                   << " is missing: run through ctest, whose fixture "
                      "sample_radial_model reconstructs the sample first";
    }
    dir_ = testing::MakeTempDir("undistort_sample");
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path model_, dir_;
};

TEST_F(UndistortSample, EveryPointReprojectsAsBefore) {
  const Reconstruction before = ReadColmapText((model_ / "sparse").string());
  const double error_before =
      ComputeModelStatistics(before).mean_reprojection_px;
  for (const char* options : {"", "--crop", "--crop --format bin"}) {
    SCOPED_TRACE(options);
    const fs::path out = dir_ / "out";
    const testing::CommandRun run = testing::RunVantage(
        "undistort " + model_.string() + " " + kImages.string() + " -o " +
        out.string() + " --overwrite " + options);
    ASSERT_EQ(run.exit_code, 0) << run.output;
    std::smatch m;
    ASSERT_TRUE(std::regex_search(
        run.output, m,
        std::regex("mean reprojection error ([0-9.]+) px before, ([0-9.]+) "
                   "px after")))
        << run.output;
    std::cout << "sample " << options << ": " << m[0] << "\n";
    EXPECT_NEAR(std::stod(m[1]), error_before, 1e-4);
    EXPECT_NEAR(std::stod(m[2]), error_before, 0.01);
    size_t images = 0;
    for (const auto& entry : fs::directory_iterator(out / "images")) {
      images += entry.path().extension() == ".jpg";
    }
    EXPECT_EQ(images, before.images().size());
    if (std::string(options).find("bin") == std::string::npos) {
      // Recomputed from the files written, not the printed figure.
      const Reconstruction after = ReadColmapText((out / "sparse/0").string());
      EXPECT_NEAR(ComputeModelStatistics(after).mean_reprojection_px,
                  error_before, 0.01);
    }
  }
}

TEST_F(UndistortSample, AgreesWithColmapsImageUndistorter) {
  if (!testing::ColmapInstalled()) {
    GTEST_SKIP() << "colmap is not installed (apt-get install colmap): "
                    "not compared with COLMAP's image_undistorter";
  }
  const fs::path ours = dir_ / "ours", colmap = dir_ / "colmap";
  ASSERT_EQ(testing::RunVantage("undistort " + model_.string() + " " +
                                kImages.string() + " -o " + ours.string() +
                                " --crop --quiet")
                .exit_code,
            0);
  ASSERT_TRUE(testing::RunColmapUndistorter(kImages, model_ / "sparse", colmap,
                                            "--blank_pixels 0"));
  const Reconstruction a = ReadColmapText((ours / "sparse/0").string());
  const Reconstruction b = ReadColmapText((colmap / "txt").string());
  testing::ExpectSameCameras(a, b);
  std::map<std::string, const Image*> theirs;
  for (const auto& [id, image] : b.images()) theirs[image.name] = &image;
  double farthest = 0;
  for (const auto& [id, image] : a.images()) {
    const Image& other = *theirs.at(image.name);
    ASSERT_EQ(image.observations.size(), other.observations.size());
    for (size_t i = 0; i < image.observations.size(); ++i) {
      farthest = std::max(
          farthest,
          (image.observations[i].xy - other.observations[i].xy).norm());
    }
    // JPEG photos, reported apart: COLMAP decodes them through FreeImage's
    // defaults (libjpeg's fast integer IDCT, no fancy upsampling: 1.16 grey
    // levels from the accurate decoding OpenCV does, on average over the
    // sample's photos) and both programs encode the result again, so the
    // pixels differ by about a grey level here; on lossless photos the two
    // agree within one (UndistortCli test, tools/check-undistort).
    const testing::ImageDifference d = testing::CompareImages(
        ours / "images" / image.name, colmap / "images" / image.name);
    std::cout << image.name << " (JPEG decoders): mean |difference| " << d.mean
              << ", max " << d.max << "\n";
    EXPECT_LT(d.mean, 2.0) << image.name;
  }
  std::cout << "largest distance between the two programs' undistorted "
               "features: "
            << farthest << " px\n";
  EXPECT_LT(farthest, 1e-6);
}

}  // namespace
}  // namespace vantage
