// `vantage undistort`: a model and its photos in, an undistorted workspace
// out, in the layout of COLMAP 3.8's image_undistorter (--output_type
// COLMAP) that dense MVS and Gaussian-splatting / NeRF trainers read:
//
//   OUT/images/NAME     each registered image, undistorted, same name and
//                       format (JPEG at quality 100, as COLMAP writes them)
//   OUT/sparse/0/       the model with PINHOLE cameras (UndistortedCamera),
//                       2D features moved to their undistorted positions,
//                       points and tracks kept; COLMAP text or binary
//
// COLMAP writes the model into OUT/sparse/ itself; trainers (3D Gaussian
// splatting, nerfstudio) read OUT/sparse/0/, hence that folder. The output
// folder appears complete or not at all (StagedOutputFolder).
#pragma once

#include <map>
#include <ostream>
#include <string>

#include "pipeline/base/progress.h"
#include "pipeline/model/types.h"
#include "pipeline/undistort/undistorted_camera.h"

namespace vantage {

enum class ColmapModelFormat { kText, kBinary };

struct UndistortWorkspaceOptions {
  std::string model_dir;   // a reconstruction folder or a text model
  std::string image_dir;   // the photos the model was made from
  std::string output_dir;  // new, or replaced with `overwrite`
  UndistortOptions camera;
  ColmapModelFormat format = ColmapModelFormat::kText;
  int num_threads = 0;  // images undistorted at once; <= 0: all cores
  bool overwrite = false;
  ProgressMode progress = ProgressMode::kAuto;
};

struct UndistortSummary {
  size_t images = 0;  // registered images written
  size_t points = 0;
  // Mean reprojection error over every observation, px, in the input
  // model and in the undistorted one.
  double mean_error_before_px = 0;
  double mean_error_after_px = 0;
  std::map<CameraId, Camera> cameras;  // the PINHOLE cameras written
  std::string model_dir;               // OUT/sparse/0
};

// Throws InputError (one line naming the file or option) for a missing
// model or image, an image whose size is not its camera's, an image that
// cannot be decoded or written, and invalid options; nothing is left
// behind then. Progress ("undistort: N / total images") goes to `log`.
UndistortSummary UndistortWorkspace(const UndistortWorkspaceOptions& options,
                                    std::ostream& log);

}  // namespace vantage
