// Ground-truth cameras of the benchmark sets, for datasets/evaluation.h:
//  - Strecha et al. (CVPR 2008, via openMVG's SfM_quality_evaluation): one
//    NAME.camera file per image holding K (3x3), d (3), R (3x3, camera to
//    world), C (3) and "w h"; a world point X projects as K R^T (X - C).
//  - Middlebury multi-view (Seitz et al. 2006): one NAME_par.txt holding a
//    count, then per image "name k11..k33 r11..r33 t1 t2 t3" with x ~
//    K (R X + t).
// See /work/shared/datasets/README.md.
#pragma once

#include <map>
#include <string>

#include <Eigen/Core>

#include "pipeline/model/ground_truth_pose.h"

namespace vantage {

struct GroundTruthCamera {
  GroundTruthPose pose;  // world_to_camera and centre, exactly as stored
  Eigen::Matrix3d K = Eigen::Matrix3d::Identity();
  Eigen::Vector3d distortion = Eigen::Vector3d::Zero();  // Strecha's d
  int width = 0, height = 0;  // 0 when the format does not say (Middlebury)
};

// Keyed by image name ("0000.jpg", "templeR0001.png").
using GroundTruth = std::map<std::string, GroundTruthCamera>;

// Every NAME.camera file in `gt_dir`, keyed by NAME. Also accepts the set's
// folder itself when it holds gt/. Throws InputError for a folder with no
// .camera file and for any malformed file.
GroundTruth ReadStrechaGroundTruth(const std::string& gt_dir);

// Throws InputError "FILE:LINE: problem" for a malformed file: a non-number,
// too few or too many numbers, a K that is not an intrinsic matrix
// (positive focal lengths, last row 0 0 1), an R that is not a rotation
// (orthonormal to 1e-3, as the files keep 6 digits, and det > 0), a bad
// image size.
GroundTruthCamera ReadStrechaCamera(const std::string& path);

// A Middlebury *_par.txt file; same checks, and the count must match.
GroundTruth ReadMiddleburyPar(const std::string& par_file);

// A folder: Strecha; a file whose name ends in _par.txt: Middlebury;
// anything else: InputError naming the path.
GroundTruth ReadGroundTruth(const std::string& path);

// The poses alone, as EvaluatePoses takes them.
std::map<std::string, GroundTruthPose> GroundTruthPoses(
    const GroundTruth& truth);

// K.txt: 9 numbers, row-major, whitespace-separated. Same checks as K above.
Eigen::Matrix3d ReadKMatrix(const std::string& path);

// K for the same camera after resizing its images by (sx, sy) =
// (new width / width, new height / height), as cv::resize does: with pixel
// centres at integer coordinates (the convention of x = K R^T (X - C) with
// the top-left pixel at 0, 0), a pixel edge at -0.5 stays at -0.5, so
//   fx' = sx fx, s' = sx s, cx' = (cx + 0.5) sx - 0.5, and likewise for y.
Eigen::Matrix3d ScaleIntrinsics(const Eigen::Matrix3d& K, double sx, double sy);

// Writers for the same two Strecha files (used to make the downscaled
// sample). Numbers are written in their shortest exact form, so values read
// from a file are written back as they were. Throw InputError on failure.
void WriteStrechaCamera(const GroundTruthCamera& camera,
                        const std::string& path);
void WriteKMatrix(const Eigen::Matrix3d& K, const std::string& path);

}  // namespace vantage
