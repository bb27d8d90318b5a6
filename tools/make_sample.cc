// vantage_make_sample SOURCE_SET OUTPUT_SET [--size 1024] [--quality 90]:
// a downscaled copy of a Strecha set (images/, gt/, K.txt) small enough to
// ship inside the repository. Images are resized with cv::INTER_AREA (the
// area average, free of aliasing) so that the longest side is --size; K.txt
// and every gt/NAME.camera get the intrinsics of the resized images
// (ScaleIntrinsics, datasets/ground_truth.h) and the new w h; R, C and d
// are copied unchanged. The output is built in OUTPUT_SET.tmp and renamed
// into place, so a failed run leaves any previous copy intact.
// tools/make-sample is the command that runs this on fountain-P11.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "datasets/ground_truth.h"
#include "pipeline/base/error.h"

namespace {

namespace fs = std::filesystem;
using vantage::InputError;

struct Args {
  std::string source;
  std::string output;
  int size = 1024;
  int quality = 90;
};

void MakeSample(const Args& args) {
  const fs::path source(args.source);
  const Eigen::Matrix3d K = vantage::ReadKMatrix((source / "K.txt").string());
  const vantage::GroundTruth truth =
      vantage::ReadStrechaGroundTruth((source / "gt").string());

  const fs::path output(args.output);
  const fs::path staging = output.string() + ".tmp";
  fs::remove_all(staging);
  fs::create_directories(staging / "images");
  fs::create_directories(staging / "gt");

  // Every image must share K.txt's size; the first one fixes the scale.
  int width = 0, height = 0, new_width = 0, new_height = 0;
  for (const auto& [name, camera] : truth) {
    const fs::path image_path = source / "images" / name;
    // Orientation tags are ignored: the ground truth is for the pixels as
    // stored.
    const cv::Mat image = cv::imread(
        image_path.string(), cv::IMREAD_COLOR | cv::IMREAD_IGNORE_ORIENTATION);
    if (image.empty()) {
      throw InputError(image_path.string() + ": cannot read the image");
    }
    if (image.cols != camera.width || image.rows != camera.height) {
      throw InputError(
          image_path.string() + ": image is " + std::to_string(image.cols) +
          "x" + std::to_string(image.rows) + " but its .camera says " +
          std::to_string(camera.width) + "x" + std::to_string(camera.height));
    }
    if (width == 0) {
      width = image.cols;
      height = image.rows;
      const double scale =
          static_cast<double>(args.size) / std::max(width, height);
      new_width = static_cast<int>(std::lround(width * scale));
      new_height = static_cast<int>(std::lround(height * scale));
    } else if (image.cols != width || image.rows != height) {
      throw InputError(image_path.string() +
                       ": images of different sizes in one set");
    }
    // cv::resize maps each axis by its own factor (new / old size), so K
    // is scaled by the same two factors, not by size / longest side alone.
    const double sx = static_cast<double>(new_width) / width;
    const double sy = static_cast<double>(new_height) / height;
    cv::Mat small;
    cv::resize(image, small, cv::Size(new_width, new_height), 0, 0,
               cv::INTER_AREA);
    const fs::path out_image = staging / "images" / name;
    if (!cv::imwrite(out_image.string(), small,
                     {cv::IMWRITE_JPEG_QUALITY, args.quality})) {
      throw InputError(out_image.string() + ": cannot write the image");
    }
    vantage::GroundTruthCamera scaled = camera;
    scaled.K = vantage::ScaleIntrinsics(camera.K, sx, sy);
    scaled.width = new_width;
    scaled.height = new_height;
    vantage::WriteStrechaCamera(scaled,
                                (staging / "gt" / (name + ".camera")).string());
    if (name == truth.begin()->first) {
      vantage::WriteKMatrix(vantage::ScaleIntrinsics(K, sx, sy),
                            (staging / "K.txt").string());
    }
    std::cout << name << ": " << width << "x" << height << " -> " << new_width
              << "x" << new_height << "\n";
  }
  fs::remove_all(output);
  fs::rename(staging, output);
  std::cout << "sample written to " << output.string() << "\n";
}

}  // namespace

int main(int argc, char** argv) {
  Args args;
  CLI::App app{"Downscaled copy of a Strecha set (images, gt, K.txt)"};
  app.add_option("SOURCE_SET", args.source,
                 "e.g. ../shared/datasets/strecha/fountain-P11")
      ->required();
  app.add_option("OUTPUT_SET", args.output, "e.g. datasets/sample/fountain-P11")
      ->required();
  app.add_option("--size", args.size, "Longest side of the copies, px")
      ->capture_default_str()
      ->check(CLI::Range(16, 100000));
  app.add_option("--quality", args.quality, "JPEG quality")
      ->capture_default_str()
      ->check(CLI::Range(1, 100));
  try {
    app.parse(argc, argv);
    MakeSample(args);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  } catch (const std::exception& e) {
    std::cerr << "vantage_make_sample: error: " << e.what() << "\n";
    return 2;
  }
  return 0;
}
