// Reconstruction statistics on a synthetic scene: counts, histograms that
// add up, and images made to stand out by injected errors.
#include "tools/inspect/reconstruction_statistics.h"

#include <gtest/gtest.h>

#include <numeric>

#include "datasets/synthetic_scene.h"

namespace vantage {
namespace {

Reconstruction Scene(double noise_px = 0.3) {
  SyntheticSceneOptions o;
  o.num_cameras = 10;
  o.num_points = 600;
  o.model = CameraModelId::kPinhole;
  o.noise_px = noise_px;
  o.seed = 11;
  // `initial` holds the noisy observations; poses and points stay exact.
  SyntheticScene scene = SynthesizeScene(o);
  Reconstruction model = scene.truth;
  for (auto& [id, image] : model.mutable_images()) {
    image.observations = scene.initial.image(id).observations;
  }
  return model;
}

double Total(const Histogram& h) {
  return std::accumulate(h.counts.begin(), h.counts.end(), 0.0);
}

const ImageStatistics& Find(const ReconstructionStatistics& s,
                            const std::string& name) {
  for (const ImageStatistics& image : s.per_image) {
    if (image.name == name) return image;
  }
  ADD_FAILURE() << name << " not found";
  return s.per_image.front();
}

TEST(ReconstructionStatistics, CountsAndHistogramsAddUp) {
  const Reconstruction model = Scene();
  const ReconstructionStatistics s =
      ComputeReconstructionStatistics(model, nullptr, {});
  EXPECT_EQ(s.registered_images, 10u);
  EXPECT_EQ(s.per_image.size(), 10u);
  EXPECT_EQ(s.points, model.points().size());
  EXPECT_EQ(s.observations, model.NumObservations());
  EXPECT_EQ(s.behind_camera, 0u);
  EXPECT_EQ(Total(s.track_length), s.points);
  EXPECT_EQ(Total(s.reprojection_error), s.observations);
  size_t per_image = 0;
  for (const ImageStatistics& image : s.per_image) {
    per_image += image.observations;
    EXPECT_TRUE(image.stands_out.empty()) << image.name;
    EXPECT_FALSE(image.position_std.has_value());
  }
  EXPECT_EQ(per_image, s.observations);
  EXPECT_NEAR(s.mean_track_length,
              static_cast<double>(s.observations) / s.points, 1e-12);
  // Gaussian noise of 0.3 px per axis: the error norm is Rayleigh, mean
  // 0.3 sqrt(pi / 2) = 0.376 px.
  EXPECT_NEAR(s.mean_error_px, 0.376, 0.03);
  EXPECT_FALSE(s.median_position_std.has_value());
}

TEST(ReconstructionStatistics, ImageWithInjectedErrorStandsOut) {
  Reconstruction model = Scene();
  Image& bad = model.mutable_images().begin()->second;
  const std::string name = bad.name;
  for (Observation& obs : bad.observations) obs.xy += Eigen::Vector2d(4, -3);
  const ReconstructionStatistics s =
      ComputeReconstructionStatistics(model, nullptr, {});
  const ImageStatistics& image = Find(s, name);
  EXPECT_GT(image.mean_error_px, 4.5);
  ASSERT_EQ(image.stands_out.size(), 1u);
  EXPECT_NE(image.stands_out[0].find("mean reprojection error"),
            std::string::npos);
  for (const ImageStatistics& other : s.per_image) {
    if (other.name != name) {
      EXPECT_TRUE(other.stands_out.empty()) << other.name;
    }
  }
}

TEST(ReconstructionStatistics, UncertaintyFromTheReport) {
  const Reconstruction model = Scene();
  nlohmann::json images = nlohmann::json::array();
  std::string loose;
  for (const auto& [id, image] : model.images()) {
    const bool is_loose = loose.empty();
    if (is_loose) loose = image.name;
    images.push_back({{"name", image.name},
                      {"position_std", is_loose ? 0.5 : 0.01},
                      {"rotation_std_deg", 0.02}});
  }
  const nlohmann::json report = {
      {"models", {{{"images", images}}}},
      {"images_not_registered",
       {{{"name", "blurry.jpg"}, {"reason", "too few matches"}}}}};
  const ReconstructionStatistics s =
      ComputeReconstructionStatistics(model, &report, {});
  EXPECT_DOUBLE_EQ(*s.median_position_std, 0.01);
  EXPECT_DOUBLE_EQ(*s.median_rotation_std_deg, 0.02);
  const ImageStatistics& image = Find(s, loose);
  EXPECT_DOUBLE_EQ(*image.position_std, 0.5);
  ASSERT_EQ(image.stands_out.size(), 1u);
  EXPECT_NE(image.stands_out[0].find("position std 0.5 is 50x"),
            std::string::npos)
      << image.stands_out[0];
  ASSERT_EQ(s.not_registered.size(), 1u);
  EXPECT_EQ(s.not_registered[0].first, "blurry.jpg");
}

TEST(ReconstructionStatistics, ImageWithFewObservationsStandsOut) {
  Reconstruction model = Scene();
  const Image& image = model.images().rbegin()->second;
  const ImageId id = image.image_id;
  const std::string name = image.name;
  // Unlink all but 5 of its features from their points.
  std::vector<Point2DIdx> linked;
  for (Point2DIdx i = 0; i < image.observations.size(); ++i) {
    if (image.observations[i].HasPoint3D()) linked.push_back(i);
  }
  ASSERT_GT(linked.size(), 30u);
  for (size_t i = 5; i < linked.size(); ++i) {
    model.DeleteTrackElement(id, linked[i], 1);
  }
  const ReconstructionStatistics s =
      ComputeReconstructionStatistics(model, nullptr, {});
  const ImageStatistics& few = Find(s, name);
  EXPECT_EQ(few.observations, 5u);
  ASSERT_EQ(few.stands_out.size(), 1u);
  EXPECT_NE(few.stands_out[0].find("only 5 observations"), std::string::npos);
  EXPECT_EQ(Total(s.track_length), s.points);
}

}  // namespace
}  // namespace vantage
