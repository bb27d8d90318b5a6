// Synthetic scenes with known truth, for tests and scaling benchmarks, in
// the spirit of COLMAP's SynthesizeDataset: cameras along a path looking at
// points in front of them, each point seen by the cameras whose image it
// falls into.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "pipeline/model/reconstruction.h"

namespace vantage {

struct SyntheticSceneOptions {
  int num_cameras = 20;   // one image per camera
  int num_points = 2000;  // 3D points, each seen by at least 2 images
  CameraModelId model = CameraModelId::kBal;  // camera model of every camera
  int width = 1024;                           // image size in pixels
  int height = 768;
  double focal = 800;     // focal length in pixels
  double noise_px = 0.0;  // Gaussian pixel noise (sigma) on observations
  double outlier_fraction = 0.0;  // observations replaced by gross outliers
  double outlier_min_px = 20;     // outliers are displaced at least this far
  int max_observations_per_point = 8;  // cap on track length
  double mean_track_length = 4;     // target mean track length, before the cap
  double camera_spacing = 1;        // distance between neighbouring cameras
  double min_depth = 5;             // nearest point depth, world units
  double max_depth = 30;            // farthest point depth, world units
  double corner_distortion_px = 3;  // radial distortion at the image corner
  // Perturbation of the initial state handed to BA (truth stays exact).
  double pose_perturbation = 0.0;   // angle-axis / translation sigma
  double point_perturbation = 0.0;  // world units sigma
  uint32_t seed = 1;                // everything is reproducible from this

  std::string Check() const;  // empty if valid, else what is wrong
};

struct SyntheticScene {
  Reconstruction truth;    // exact poses, points and noise-free pixels
  Reconstruction initial;  // noisy observations, perturbed poses and points
  std::vector<bool> is_outlier;  // per observation, in image-id then
                                 // observation order
};

SyntheticScene SynthesizeScene(const SyntheticSceneOptions& options);

}  // namespace vantage
