#include "datasets/synthetic_scene.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <functional>
#include <iostream>
#include <stdexcept>
#include <vector>

namespace vantage {
namespace {

// Written again here rather than taken from the library, so that a wrong
// convention in the generator cannot hide behind the same wrong helper.
bool InsideImage(const Camera& camera, const Eigen::Vector2d& pixel) {
  const bool centred = camera.model == CameraModelId::kBal;
  const double x0 = centred ? -camera.width / 2.0 : 0;
  const double y0 = centred ? -camera.height / 2.0 : 0;
  return pixel.x() >= x0 && pixel.x() <= x0 + camera.width && pixel.y() >= y0 &&
         pixel.y() <= y0 + camera.height;
}

// Observations in image-id then observation order, as is_outlier is.
std::vector<const Observation*> Flat(const Reconstruction& r) {
  std::vector<const Observation*> flat;
  for (const auto& [id, image] : r.images()) {
    for (const Observation& obs : image.observations) flat.push_back(&obs);
  }
  return flat;
}

// Bitwise equality of everything the generator writes.
bool Identical(const Reconstruction& a, const Reconstruction& b) {
  if (a.cameras().size() != b.cameras().size() ||
      a.images().size() != b.images().size() ||
      a.points().size() != b.points().size()) {
    return false;
  }
  for (const auto& [id, camera] : a.cameras()) {
    const Camera& other = b.camera(id);
    if (camera.model != other.model || camera.params != other.params ||
        camera.width != other.width || camera.height != other.height) {
      return false;
    }
  }
  for (const auto& [id, image] : a.images()) {
    const Image& other = b.image(id);
    if (image.pose.params != other.pose.params ||
        image.observations.size() != other.observations.size()) {
      return false;
    }
    for (size_t k = 0; k < image.observations.size(); ++k) {
      if (image.observations[k].xy != other.observations[k].xy ||
          image.observations[k].point3d_id !=
              other.observations[k].point3d_id) {
        return false;
      }
    }
  }
  for (const auto& [id, point] : a.points()) {
    const Point3D& other = b.point(id);
    if (point.xyz != other.xyz || point.color != other.color ||
        point.track.size() != other.track.size()) {
      return false;
    }
  }
  return true;
}

SyntheticSceneOptions Noisy() {
  SyntheticSceneOptions options;
  options.noise_px = 0.5;
  options.outlier_fraction = 0.05;
  options.pose_perturbation = 1e-3;
  options.point_perturbation = 1e-2;
  return options;
}

TEST(SyntheticScene, SameSeedGivesBitIdenticalScenes) {
  const SyntheticScene a = SynthesizeScene(Noisy());
  const SyntheticScene b = SynthesizeScene(Noisy());
  EXPECT_TRUE(Identical(a.truth, b.truth));
  EXPECT_TRUE(Identical(a.initial, b.initial));
  EXPECT_EQ(a.is_outlier, b.is_outlier);
}

TEST(SyntheticScene, DifferentSeedGivesDifferentScene) {
  SyntheticSceneOptions other = Noisy();
  other.seed = 2;
  const SyntheticScene a = SynthesizeScene(Noisy());
  const SyntheticScene b = SynthesizeScene(other);
  EXPECT_FALSE(Identical(a.truth, b.truth));
  EXPECT_FALSE(Identical(a.initial, b.initial));
}

TEST(SyntheticScene, TruthReprojectsExactlyForEveryModel) {
  for (CameraModelId model : AllCameraModels()) {
    SCOPED_TRACE(ModelInfo(model).name);
    SyntheticSceneOptions options = Noisy();
    options.model = model;
    const SyntheticScene scene = SynthesizeScene(options);
    EXPECT_LT(scene.truth.RmsReprojectionError(), 1e-9);
    // With noise 0 and no perturbation the initial state is the truth.
    options.noise_px = 0;
    options.outlier_fraction = 0;
    options.pose_perturbation = 0;
    options.point_perturbation = 0;
    EXPECT_LT(SynthesizeScene(options).initial.RmsReprojectionError(), 1e-9);
  }
}

TEST(SyntheticScene, TruthPointsAreInFrontAndInsideTheImage) {
  for (CameraModelId model : AllCameraModels()) {
    SCOPED_TRACE(ModelInfo(model).name);
    SyntheticSceneOptions options;
    options.model = model;
    const Reconstruction truth = SynthesizeScene(options).truth;
    for (const auto& [id, image] : truth.images()) {
      const Camera& camera = truth.camera(image.camera_id);
      ASSERT_EQ(image.camera_id, id);
      ASSERT_EQ(static_cast<int>(camera.params.size()),
                ModelInfo(model).num_params);
      for (const Observation& obs : image.observations) {
        const Eigen::Vector3d p =
            image.pose.Apply(truth.point(obs.point3d_id).xyz);
        const double depth = LooksDownPositiveZ(model) ? p.z() : -p.z();
        ASSERT_GT(depth, 0);
        ASSERT_TRUE(InsideImage(camera, obs.xy)) << obs.xy.transpose();
      }
    }
  }
}

TEST(SyntheticScene, DistortionIsAFewPixelsAtTheCorner) {
  SyntheticSceneOptions options;
  for (CameraModelId model : {CameraModelId::kBal, CameraModelId::kRadial,
                              CameraModelId::kSimpleRadial}) {
    options.model = model;
    const Camera camera =
        SynthesizeScene(options).truth.cameras().begin()->second;
    const double rc =
        std::hypot(options.width / 2.0, options.height / 2.0) / options.focal;
    // A camera-frame point on the ray of the undistorted corner.
    const double z = LooksDownPositiveZ(model) ? 1 : -1;
    const Eigen::Vector3d ray(rc * std::sqrt(0.5), rc * std::sqrt(0.5), z);
    Eigen::Vector2d with, without;
    ProjectWithModel(model, camera.params.data(), ray.data(), with.data());
    std::vector<double> plain = camera.params;
    for (int k : ModelInfo(model).distortion_indices) plain[k] = 0;
    ProjectWithModel(model, plain.data(), ray.data(), without.data());
    const double shift = (with - without).norm();
    EXPECT_GT(shift, 1) << ModelInfo(model).name;
    EXPECT_LT(shift, 5) << ModelInfo(model).name;
  }
}

TEST(SyntheticScene, TracksAreLocalAndEveryCameraSeesManyPoints) {
  SyntheticSceneOptions options;
  const Reconstruction truth = SynthesizeScene(options).truth;
  ASSERT_EQ(static_cast<int>(truth.images().size()), options.num_cameras);
  ASSERT_EQ(static_cast<int>(truth.points().size()), options.num_points);
  for (const auto& [id, point] : truth.points()) {
    ASSERT_GE(point.track.size(), 2u);
    ASSERT_LE(static_cast<int>(point.track.size()),
              options.max_observations_per_point);
    // A window of consecutive cameras, as a feature tracked along a street.
    for (size_t k = 1; k < point.track.size(); ++k) {
      ASSERT_EQ(point.track[k].image_id, point.track[k - 1].image_id + 1);
    }
  }
  for (const auto& [id, image] : truth.images()) {
    EXPECT_GE(image.observations.size(), 200u) << "image " << id;
  }
}

TEST(SyntheticScene, InitialKeepsIdsOrderAndIntrinsics) {
  const SyntheticSceneOptions options = Noisy();
  const SyntheticScene scene = SynthesizeScene(options);
  ASSERT_EQ(scene.initial.images().size(), scene.truth.images().size());
  for (const auto& [id, camera] : scene.truth.cameras()) {
    EXPECT_EQ(scene.initial.camera(id).params, camera.params);
  }
  for (const auto& [id, image] : scene.truth.images()) {
    const Image& initial = scene.initial.image(id);
    ASSERT_EQ(initial.observations.size(), image.observations.size());
    for (size_t k = 0; k < image.observations.size(); ++k) {
      ASSERT_EQ(initial.observations[k].point3d_id,
                image.observations[k].point3d_id);
    }
  }
  // Perturbations have the requested standard deviation.
  double pose_sq = 0, point_sq = 0;
  for (const auto& [id, image] : scene.truth.images()) {
    for (int k = 0; k < 6; ++k) {
      pose_sq += std::pow(
          scene.initial.image(id).pose.params[k] - image.pose.params[k], 2);
    }
  }
  for (const auto& [id, point] : scene.truth.points()) {
    point_sq += (scene.initial.point(id).xyz - point.xyz).squaredNorm();
  }
  const double pose_rms = std::sqrt(pose_sq / (6 * options.num_cameras));
  const double point_rms = std::sqrt(point_sq / (3 * options.num_points));
  EXPECT_NEAR(pose_rms, options.pose_perturbation,
              0.25 * options.pose_perturbation);
  EXPECT_NEAR(point_rms, options.point_perturbation,
              0.05 * options.point_perturbation);
}

TEST(SyntheticScene, OutliersMatchTheFractionAndAreFarFromTheTruth) {
  SyntheticSceneOptions options = Noisy();
  options.outlier_fraction = 0.1;
  const SyntheticScene scene = SynthesizeScene(options);
  const auto truth = Flat(scene.truth);
  const auto initial = Flat(scene.initial);
  ASSERT_EQ(scene.is_outlier.size(), truth.size());
  size_t count = 0;
  for (size_t k = 0; k < truth.size(); ++k) {
    const double shift = (initial[k]->xy - truth[k]->xy).norm();
    if (scene.is_outlier[k]) {
      ++count;
      EXPECT_GE(shift, options.outlier_min_px);
      EXPECT_LE(shift, 5 * options.outlier_min_px);
    } else {
      EXPECT_LT(shift, 10 * options.noise_px);  // far inside any outlier
    }
  }
  EXPECT_NEAR(static_cast<double>(count),
              options.outlier_fraction * truth.size(), 1.0);
}

TEST(SyntheticScene, InliersDoNotDependOnTheOutlierFraction) {
  SyntheticSceneOptions clean = Noisy();
  clean.outlier_fraction = 0;
  const SyntheticScene with = SynthesizeScene(Noisy());
  const SyntheticScene without = SynthesizeScene(clean);
  EXPECT_TRUE(Identical(with.truth, without.truth));
  const auto a = Flat(with.initial);
  const auto b = Flat(without.initial);
  for (size_t k = 0; k < a.size(); ++k) {
    if (!with.is_outlier[k]) {
      ASSERT_EQ(a[k]->xy, b[k]->xy);
    }
  }
}

TEST(SyntheticScene, NoiseHasTheRequestedSigma) {
  SyntheticSceneOptions options;
  options.num_cameras = 200;
  options.num_points = 20000;
  options.noise_px = 0.7;
  const SyntheticScene scene = SynthesizeScene(options);
  const auto truth = Flat(scene.truth);
  const auto initial = Flat(scene.initial);
  double sum = 0;
  for (size_t k = 0; k < truth.size(); ++k) {
    sum += (initial[k]->xy - truth[k]->xy).squaredNorm();
  }
  const double rms = std::sqrt(sum / truth.size());
  const double expected = options.noise_px * std::sqrt(2.0);
  EXPECT_NEAR(rms, expected, 0.05 * expected);
}

TEST(SyntheticScene, CheckRejectsBadOptions) {
  EXPECT_EQ(SyntheticSceneOptions().Check(), "");
  const std::vector<std::function<void(SyntheticSceneOptions&)>> breakers = {
      [](auto& o) { o.num_cameras = 1; },
      [](auto& o) { o.num_points = 0; },
      [](auto& o) { o.model = static_cast<CameraModelId>(42); },
      [](auto& o) { o.width = 0; },
      [](auto& o) { o.focal = -1; },
      [](auto& o) { o.focal = std::nan(""); },
      [](auto& o) { o.noise_px = -0.1; },
      [](auto& o) { o.outlier_fraction = 1.5; },
      [](auto& o) { o.outlier_min_px = 0; },
      [](auto& o) { o.max_observations_per_point = 1; },
      [](auto& o) { o.mean_track_length = 1; },
      [](auto& o) { o.mean_track_length = 9; },
      [](auto& o) { o.camera_spacing = 0; },
      [](auto& o) { o.min_depth = 0; },
      [](auto& o) { o.min_depth = 40; },
      [](auto& o) { o.camera_spacing = 100; },
      [](auto& o) { o.corner_distortion_px = 500; },
      [](auto& o) { o.pose_perturbation = -1; },
      [](auto& o) { o.point_perturbation = INFINITY; },
  };
  for (size_t k = 0; k < breakers.size(); ++k) {
    SyntheticSceneOptions options;
    breakers[k](options);
    EXPECT_NE(options.Check(), "") << "breaker " << k;
    EXPECT_THROW(SynthesizeScene(options), std::invalid_argument)
        << "breaker " << k;
  }
}

TEST(SyntheticScene, LargeSceneIsSparse) {
  SyntheticSceneOptions options;
  options.num_cameras = 1000;
  options.num_points = 200000;
  options.noise_px = 0.5;
  const auto start = std::chrono::steady_clock::now();
  const SyntheticScene scene = SynthesizeScene(options);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start)
          .count();
  const size_t observations = scene.truth.NumObservations();
  const double mean_track =
      static_cast<double>(observations) / options.num_points;
  std::cout << "[ timing   ] " << options.num_cameras << " cameras, "
            << options.num_points << " points, " << observations
            << " observations (mean track " << mean_track << ") in " << seconds
            << " s\n";
  EXPECT_GT(mean_track, 2);
  EXPECT_LT(mean_track, 8);
  size_t fewest = observations;
  for (const auto& [id, image] : scene.truth.images()) {
    fewest = std::min(fewest, image.observations.size());
  }
  EXPECT_GE(fewest, 200u);
  for (const auto& [id, point] : scene.truth.points()) {
    ASSERT_GE(point.track.size(), 2u);
    ASSERT_LT(point.track.back().image_id - point.track.front().image_id,
              static_cast<ImageId>(options.max_observations_per_point));
  }
}

}  // namespace
}  // namespace vantage
