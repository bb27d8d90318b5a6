// `vantage undistort` as a user runs it, on a small synthetic workspace
// (RADIAL cameras, PNG and JPEG photos): the layout COLMAP's
// image_undistorter writes, the refusals, and, when COLMAP 3.8 is
// installed, the same cameras and images as its image_undistorter.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <random>

#include "datasets/synthetic_scene.h"
#include "io/models/colmap_model.h"
#include "tests/pipeline/undistort/colmap_runner.h"
#include "tests/support/vantage_cli.h"

namespace vantage {
namespace {

namespace fs = std::filesystem;
using testing::CommandRun;
using testing::RunVantage;

// Four RADIAL cameras (12 px of distortion at the corners) with their
// photos: a smooth random texture, two as PNG and two as JPEG.
struct Workspace {
  fs::path dir, model, images;
  Reconstruction reconstruction;
};

Workspace MakeWorkspace(const std::string& name) {
  Workspace w;
  w.dir = testing::MakeTempDir(name);
  w.model = w.dir / "model" / "sparse";
  w.images = w.dir / "images";
  fs::create_directories(w.images);
  SyntheticSceneOptions options;
  options.num_cameras = 4;
  options.num_points = 300;
  options.model = CameraModelId::kRadial;
  options.width = 320;
  options.height = 240;
  options.focal = 300;
  options.corner_distortion_px = 12;
  options.seed = 9;
  w.reconstruction = SynthesizeScene(options).truth;
  std::mt19937 rng(2);
  int k = 0;
  for (auto& [id, image] : w.reconstruction.mutable_images()) {
    image.name = "photo_" + std::to_string(id) + (k++ % 2 ? ".jpg" : ".png");
    cv::Mat noise(24, 32, CV_8UC3);
    cv::randu(noise, cv::Scalar::all(0), cv::Scalar::all(255));
    cv::Mat photo;
    cv::resize(noise, photo, cv::Size(320, 240), 0, 0, cv::INTER_CUBIC);
    cv::imwrite((w.images / image.name).string(), photo);
  }
  WriteColmapText(w.reconstruction, w.model.string());
  return w;
}

std::string Args(const Workspace& w, const fs::path& out,
                 const std::string& extra = "") {
  return "undistort " + w.model.parent_path().string() + " " +
         w.images.string() + " -o " + out.string() + " " + extra;
}

TEST(UndistortCli, WritesImagesAndAPinholeModelInColmapsLayout) {
  const Workspace w = MakeWorkspace("undistort_layout");
  const fs::path out = w.dir / "out";
  const CommandRun run = RunVantage(Args(w, out));
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_NE(run.output.find("undistort: 4 / 4 images"), std::string::npos)
      << run.output;
  const Reconstruction model = ReadColmapText((out / "sparse/0").string());
  EXPECT_EQ(model.images().size(), 4u);
  EXPECT_EQ(model.points().size(), w.reconstruction.points().size());
  for (const auto& [id, image] : model.images()) {
    const Camera& camera = model.camera(image.camera_id);
    EXPECT_EQ(camera.model, CameraModelId::kPinhole);
    const fs::path photo = out / "images" / image.name;
    const cv::Mat pixels = cv::imread(photo.string(), cv::IMREAD_UNCHANGED);
    ASSERT_FALSE(pixels.empty()) << photo;
    EXPECT_EQ(pixels.cols, camera.width) << image.name;
    EXPECT_EQ(pixels.rows, camera.height) << image.name;
    // Same format as the input: PNG's or JPEG's signature.
    std::ifstream in(photo, std::ios::binary);
    const bool png = image.name.find(".png") != std::string::npos;
    EXPECT_EQ(in.get(), png ? 0x89 : 0xFF) << image.name;
  }
  // The binary model instead of the text one.
  const fs::path bin = w.dir / "bin";
  ASSERT_EQ(RunVantage(Args(w, bin, "--format bin --crop --quiet")).exit_code,
            0);
  for (const char* file : {"cameras.bin", "images.bin", "points3D.bin"}) {
    EXPECT_TRUE(fs::exists(bin / "sparse/0" / file)) << file;
  }
  EXPECT_FALSE(fs::exists(bin / "sparse/0/cameras.txt"));
  fs::remove_all(w.dir);
}

// One line naming the file or the option, exit code 2, nothing left.
void ExpectRefused(const CommandRun& run, const std::string& names,
                   const fs::path& dir) {
  EXPECT_EQ(run.exit_code, 2) << run.output;
  EXPECT_NE(run.output.find(names), std::string::npos) << run.output;
  for (const fs::directory_entry& e : fs::directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    EXPECT_TRUE(name == "model" || name == "images" || name == "out")
        << "left behind: " << name;
  }
}

TEST(UndistortCli, RefusesBadInputAndLeavesNothingBehind) {
  const Workspace w = MakeWorkspace("undistort_refusals");
  const fs::path out = w.dir / "new";
  ExpectRefused(RunVantage(Args(w, out, "--format png")), "--format", w.dir);
  const std::string first = w.reconstruction.images().begin()->second.name;
  // A photo of the wrong size.
  const fs::path photo = w.images / first;
  const cv::Mat original = cv::imread(photo.string(), cv::IMREAD_UNCHANGED);
  cv::Mat small;
  cv::resize(original, small, cv::Size(160, 120));
  cv::imwrite(photo.string(), small);
  ExpectRefused(RunVantage(Args(w, out)), photo.string(), w.dir);
  // A missing photo.
  fs::remove(photo);
  ExpectRefused(RunVantage(Args(w, out)), photo.string(), w.dir);
  cv::imwrite(photo.string(), original);
  // An existing output folder.
  fs::create_directories(w.dir / "out");
  ExpectRefused(RunVantage(Args(w, w.dir / "out")), "--overwrite", w.dir);
  EXPECT_EQ(RunVantage(Args(w, w.dir / "out", "--overwrite --quiet")).exit_code,
            0);
  fs::remove_all(w.dir);
}

// COLMAP 3.8's image_undistorter on the same workspace, with the same
// options, when it is installed: the same PINHOLE cameras to the last
// digit, and on the lossless PNG photos every value on the area both drew
// within 1 grey level (issue 15's requirement; the lens moves the corners
// by 12 px, 6 % of the corner radius). The JPEG photos are reported apart:
// COLMAP decodes them through FreeImage's defaults (libjpeg's fast integer
// IDCT, no fancy upsampling), OpenCV with the accurate IDCT, so their
// pixels differ by about a grey level before any undistortion.
TEST(UndistortCli, AgreesWithColmapsImageUndistorter) {
  if (!testing::ColmapInstalled()) {
    GTEST_SKIP() << "colmap is not installed (apt-get install colmap): "
                    "not compared with COLMAP's image_undistorter";
  }
  const Workspace w = MakeWorkspace("undistort_colmap");
  for (const auto& [ours, theirs] :
       {std::pair{"", "--blank_pixels 1"},
        std::pair{"--crop", "--blank_pixels 0"},
        std::pair{"--max-image-size 200",
                  "--blank_pixels 1 --max_image_size 200"}}) {
    SCOPED_TRACE(ours);
    const fs::path out = w.dir / "ours", colmap = w.dir / "colmap";
    fs::remove_all(out);
    ASSERT_EQ(
        RunVantage(Args(w, out, std::string(ours) + " --quiet")).exit_code, 0);
    ASSERT_TRUE(
        testing::RunColmapUndistorter(w.images, w.model, colmap, theirs));
    const Reconstruction a = ReadColmapText((out / "sparse/0").string());
    const Reconstruction b = ReadColmapText((colmap / "txt").string());
    testing::ExpectSameCameras(a, b);
    for (const auto& [id, image] : a.images()) {
      const bool png = image.name.find(".png") != std::string::npos;
      const testing::ImageDifference d = testing::CompareImages(
          out / "images" / image.name, colmap / "images" / image.name);
      std::cout << image.name << " " << ours << (png ? "" : " (JPEG decoders)")
                << ": mean |difference| " << d.mean << ", max " << d.max
                << ", differing: " << 100 * d.share_differing << " % of "
                << d.compared << " values\n";
      EXPECT_GT(d.compared, 0u);
      if (png) {
        EXPECT_LE(d.max, 1) << image.name;
      } else {
        // The decoders' difference with a margin: measured 1.6-1.7 grey
        // levels on this noise texture (1.16 on the fountain photos).
        EXPECT_LT(d.mean, 2.5) << image.name;
      }
    }
    fs::remove_all(colmap);
  }
  fs::remove_all(w.dir);
}

}  // namespace
}  // namespace vantage
