// The undistorted model: the same points and tracks seen through PINHOLE
// cameras, each feature moved to where that camera sees its ray, so that
// every point reprojects as well as it did.
#include "pipeline/undistort/undistort_model.h"

#include <gtest/gtest.h>

#include "datasets/synthetic_scene.h"
#include "pipeline/sfm/reconstruction_report.h"
#include "pipeline/undistort/undistorted_camera.h"

namespace vantage {
namespace {

std::map<CameraId, Camera> Pinholes(const Reconstruction& model,
                                    const UndistortOptions& options) {
  std::map<CameraId, Camera> pinholes;
  for (const auto& [id, camera] : model.cameras()) {
    pinholes[id] = UndistortedCamera(camera, options);
  }
  return pinholes;
}

SyntheticScene RadialScene(double corner_distortion_px, double noise_px) {
  SyntheticSceneOptions options;
  options.num_cameras = 8;
  options.num_points = 1500;
  options.model = CameraModelId::kRadial;
  options.corner_distortion_px = corner_distortion_px;
  options.noise_px = noise_px;
  options.seed = 4;
  return SynthesizeScene(options);
}

TEST(UndistortModel, ExactObservationsStayExact) {
  // Strong distortion: 30 px at the image corners.
  const Reconstruction truth = RadialScene(30, 0).truth;
  const Reconstruction out = UndistortModel(truth, Pinholes(truth, {}));
  for (const auto& [id, camera] : out.cameras()) {
    EXPECT_EQ(camera.model, CameraModelId::kPinhole);
  }
  EXPECT_EQ(out.points().size(), truth.points().size());
  EXPECT_EQ(out.NumObservations(), truth.NumObservations());
  EXPECT_LT(ComputeModelStatistics(out).mean_reprojection_px, 1e-6);
  for (const auto& [id, point] : out.points()) {
    EXPECT_EQ(point.track.size(), truth.point(id).track.size());
    EXPECT_LT(point.error, 1e-6);
  }
}

// With 0.5 px of noise the errors move only by how much the distortion
// stretches pixels locally, which for a lens of 3 px at the corners (a
// typical refined camera; the embedded sample's is under 1 px) keeps the
// mean to 0.01 px, for the crop and the full frame alike (the focal length
// is kept). At 30 px the stretch reaches ~5% at the corners and the mean
// moves by 0.015 px: the errors are then different pixels, not worse.
TEST(UndistortModel, NoisyObservationsKeepTheirMeanError) {
  // Unperturbed poses and points, noisy features.
  const Reconstruction noisy = RadialScene(3, 0.5).initial;
  const double before = ComputeModelStatistics(noisy).mean_reprojection_px;
  for (double blank_pixels : {0.0, 1.0}) {
    UndistortOptions options;
    options.blank_pixels = blank_pixels;
    const Reconstruction out = UndistortModel(noisy, Pinholes(noisy, options));
    const double after = ComputeModelStatistics(out).mean_reprojection_px;
    std::cout << "blank_pixels " << blank_pixels << ": mean error " << before
              << " px before, " << after << " px after\n";
    EXPECT_GT(before, 0.3);
    EXPECT_NEAR(after, before, 0.01);
  }
}

}  // namespace
}  // namespace vantage
