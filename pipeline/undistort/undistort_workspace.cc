#include "pipeline/undistort/undistort_workspace.h"

#include <algorithm>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <vector>

#include "io/files/staged_output_folder.h"
#include "io/images/image_reader.h"
#include "io/models/colmap_binary_model.h"
#include "io/models/colmap_model.h"
#include "io/models/colmap_model_folder.h"
#include "pipeline/base/error.h"
#include "pipeline/base/parallel_for.h"
#include "pipeline/sfm/reconstruction_report.h"
#include "pipeline/undistort/undistort_image.h"
#include "pipeline/undistort/undistort_model.h"

namespace vantage {
namespace {

namespace fs = std::filesystem;

// COLMAP writes undistorted JPEGs at FreeImage's JPEG_QUALITYSUPERB (100),
// so that the images fed to dense matching carry no new artefacts.
constexpr int kJpegQuality = 100;

std::vector<const Image*> RegisteredImages(const Reconstruction& model) {
  std::vector<const Image*> images;
  for (const auto& [id, image] : model.images()) {
    if (image.registered) images.push_back(&image);
  }
  return images;
}

// Every photo is there before any work starts, so that a missing one is
// reported at once rather than after minutes of undistortion.
void CheckImagesExist(const std::vector<const Image*>& images,
                      const std::string& image_dir) {
  std::error_code ec;
  if (!fs::is_directory(image_dir, ec)) {
    throw InputError(image_dir + ": not a folder");
  }
  for (const Image* image : images) {
    const fs::path path = fs::path(image_dir) / image->name;
    if (!fs::is_regular_file(path, ec)) {
      throw InputError(path.string() + ": image of the model not found");
    }
  }
}

// The camera is drawn as it was: the photo itself will do.
bool CopiesUnchanged(const Camera& camera, const Camera& pinhole) {
  return IsUndistorted(camera) && pinhole.width == camera.width &&
         pinhole.height == camera.height;
}

void UndistortOneImage(const Image& image, const Camera& camera,
                       const Camera& pinhole, const fs::path& source,
                       const fs::path& target) {
  std::error_code ec;
  fs::create_directories(target.parent_path(), ec);
  if (CopiesUnchanged(camera, pinhole)) {
    fs::copy_file(source, target, ec);
    if (ec) {
      throw InputError(target.string() + ": cannot write: " + ec.message());
    }
    return;
  }
  const cv::Mat photo = ReadImage(source.string(), nullptr);
  if (photo.cols != camera.width || photo.rows != camera.height) {
    throw InputError(source.string() + ": " + std::to_string(photo.cols) +
                     " x " + std::to_string(photo.rows) + " px, but camera " +
                     std::to_string(camera.camera_id) + " of image " +
                     image.name + " is " + std::to_string(camera.width) +
                     " x " + std::to_string(camera.height));
  }
  const cv::Mat undistorted = UndistortImage(photo, camera, pinhole);
  bool written = false;
  try {
    written = cv::imwrite(target.string(), undistorted,
                          {cv::IMWRITE_JPEG_QUALITY, kJpegQuality});
  } catch (const cv::Exception& e) {
    throw InputError(target.string() + ": cannot write (OpenCV: " + e.err +
                     ")");
  }
  if (!written) throw InputError(target.string() + ": cannot write");
}

}  // namespace

UndistortSummary UndistortWorkspace(const UndistortWorkspaceOptions& options,
                                    std::ostream& log) {
  if (const std::string problem = options.camera.Check(); !problem.empty()) {
    throw InputError(problem);
  }
  const std::string model_dir = RequireColmapTextModel(options.model_dir);
  const Reconstruction model = ReadColmapText(model_dir);
  const std::vector<const Image*> images = RegisteredImages(model);
  if (images.empty()) throw InputError(model_dir + ": no registered images");
  CheckImagesExist(images, options.image_dir);

  UndistortSummary summary;
  for (const auto& [id, camera] : model.cameras()) {
    summary.cameras[id] = UndistortedCamera(camera, options.camera);
  }
  StagedOutputFolder output(options.output_dir, options.overwrite);
  const fs::path staging(output.path());

  // One image per job: at most num_threads photos are decoded at once.
  Progress progress("undistort", "images", images.size(), log,
                    options.progress);
  ParallelFor(images.size(), ThreadsFor(options.num_threads, images.size()),
              [&](size_t i) {
                const Image& image = *images[i];
                UndistortOneImage(image, model.camera(image.camera_id),
                                  summary.cameras.at(image.camera_id),
                                  fs::path(options.image_dir) / image.name,
                                  staging / "images" / image.name);
                progress.Advance();
              });
  progress.Finish();

  const Reconstruction undistorted = UndistortModel(model, summary.cameras);
  const fs::path sparse = staging / "sparse" / "0";
  if (options.format == ColmapModelFormat::kBinary) {
    WriteColmapBinary(undistorted, sparse.string());
  } else {
    WriteColmapText(undistorted, sparse.string());
  }
  output.Commit();

  summary.images = images.size();
  summary.points = undistorted.points().size();
  summary.mean_error_before_px =
      ComputeModelStatistics(model).mean_reprojection_px;
  summary.mean_error_after_px =
      ComputeModelStatistics(undistorted).mean_reprojection_px;
  summary.model_dir = (fs::path(output.final_path()) / "sparse" / "0").string();
  return summary;
}

}  // namespace vantage
