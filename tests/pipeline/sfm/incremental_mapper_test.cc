// The incremental mapper on synthetic scenes with known truth.
#include "pipeline/sfm/incremental_mapper.h"

#include <gtest/gtest.h>

#include "datasets/synthetic_mapper_input.h"

namespace vantage {
namespace {

SyntheticSceneOptions SceneOptions() {
  SyntheticSceneOptions o;
  o.num_cameras = 14;
  o.num_points = 4000;
  o.model = CameraModelId::kPinhole;
  o.noise_px = 0.5;
  o.mean_track_length = 5;
  o.seed = 9;
  return o;
}

TEST(IncrementalMapper, RegistersEveryImageOfASyntheticScene) {
  auto data = MakeSyntheticMapperInput(SceneOptions(), 0.01);
  MapperOptions options;
  const MapperResult result = RunIncrementalMapper(data.input, options);
  for (const auto& [id, why] : result.unregistered) {
    std::cout << "unregistered " << id << ": " << why << "\n";
  }
  ASSERT_EQ(result.models.size(), 1u);
  const Reconstruction& rec = result.models[0].reconstruction;
  EXPECT_EQ(rec.NumRegisteredImages(), data.input.images.size());
  EXPECT_TRUE(result.unregistered.empty());
  EXPECT_GT(rec.points().size(), 3000u);
  EXPECT_LT(rec.RmsReprojectionError(), 1.0);

  const auto eval = EvaluatePoses(RegisteredPosesByName(rec), data.truth);
  ASSERT_TRUE(eval.has_value());
  std::cout << "median rotation error " << eval->median_rotation_deg
            << " deg, median position error " << eval->median_position
            << " (extent " << eval->scene_extent << ")\n";
  EXPECT_LT(eval->max_rotation_deg, 0.1);
  EXPECT_LT(eval->max_position, 0.005 * eval->scene_extent);
  // Pose uncertainty comes with the final bundle adjustment.
  EXPECT_EQ(result.models[0].final_ba.uncertainty.size(),
            data.input.images.size());
}

TEST(IncrementalMapper, IsDeterministic) {
  auto data = MakeSyntheticMapperInput(SceneOptions(), 0.01);
  const MapperResult a = RunIncrementalMapper(data.input, MapperOptions());
  const MapperResult b = RunIncrementalMapper(data.input, MapperOptions());
  ASSERT_EQ(a.models.size(), b.models.size());
  const auto& ra = a.models[0].reconstruction;
  const auto& rb = b.models[0].reconstruction;
  ASSERT_EQ(ra.points().size(), rb.points().size());
  for (const auto& [id, image] : ra.images()) {
    EXPECT_EQ(image.pose.params, rb.image(id).pose.params);
  }
}

// The threads split the BA's sums and the retriangulation's tracks the
// same way on any count, so the model's bits do not depend on it.
TEST(IncrementalMapper, GivesTheSameModelOnOneAndTwoThreads) {
  auto data = MakeSyntheticMapperInput(SceneOptions(), 0.01);
  MapperOptions one, two;
  one.ba_threads = 1;
  two.ba_threads = 2;
  const MapperResult a = RunIncrementalMapper(data.input, one);
  const MapperResult b = RunIncrementalMapper(data.input, two);
  ASSERT_EQ(a.models.size(), b.models.size());
  const auto& ra = a.models[0].reconstruction;
  const auto& rb = b.models[0].reconstruction;
  ASSERT_EQ(ra.points().size(), rb.points().size());
  for (const auto& [id, point] : ra.points()) {
    ASSERT_EQ(rb.points().count(id), 1u);
    EXPECT_EQ(point.xyz, rb.point(id).xyz);
  }
  for (const auto& [id, image] : ra.images()) {
    EXPECT_EQ(image.pose.params, rb.image(id).pose.params);
  }
}

TEST(IncrementalMapper, DisconnectedScenesGiveTwoModels) {
  auto first = MakeSyntheticMapperInput(SceneOptions(), 0.0);
  SyntheticSceneOptions other = SceneOptions();
  other.num_cameras = 8;
  other.seed = 21;
  auto second = MakeSyntheticMapperInput(other, 0.0);
  MapperInput input = first.input;
  AppendDisjointScene(second.input, "other_", &input);
  const MapperResult result = RunIncrementalMapper(input, MapperOptions());
  ASSERT_EQ(result.models.size(), 2u);
  EXPECT_EQ(result.models[0].reconstruction.NumRegisteredImages(), 14u);
  EXPECT_EQ(result.models[1].reconstruction.NumRegisteredImages(), 8u);
}

}  // namespace
}  // namespace vantage
