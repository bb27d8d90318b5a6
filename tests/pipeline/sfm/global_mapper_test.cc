// The global mapper on synthetic scenes with known truth, against the
// incremental mapper on the same input.
#include "pipeline/sfm/global_mapper.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <map>
#include <random>
#include <set>

#include "datasets/synthetic_mapper_input.h"
#include "pipeline/global/cycle_check.h"
#include "pipeline/sfm/mapper_choice.h"
#include "pipeline/sfm/relative_rotations.h"
#include "pipeline/sfm/track_builder.h"

namespace vantage {
namespace {

SyntheticSceneOptions SceneOptions(int width, int height, double focal) {
  SyntheticSceneOptions o;
  o.num_cameras = 16;
  o.num_points = 4000;
  o.model = CameraModelId::kPinhole;
  o.width = width;
  o.height = height;
  o.focal = focal;
  o.noise_px = 0.5;
  o.mean_track_length = 5;
  o.seed = 9;
  return o;
}

bool AnyNoteSays(const std::vector<std::string>& notes,
                 const std::string& text) {
  for (const std::string& n : notes) {
    if (n.find(text) != std::string::npos) return true;
  }
  return false;
}

PoseEvaluation Evaluate(const MapperResult& result,
                        const SyntheticMapperData& data) {
  EXPECT_FALSE(result.models.empty());
  if (result.models.empty()) return {};
  const auto eval = EvaluatePoses(
      RegisteredPosesByName(result.models[0].reconstruction), data.truth);
  EXPECT_TRUE(eval.has_value());
  return eval.value_or(PoseEvaluation{});
}

// At two resolutions and focal lengths (the gates are in pixels at the
// image, so they must hold at both): every image in one model, pose
// errors at the noise level, and no worse than the incremental mapper's
// by more than a tenth.
class GlobalMapperAtResolution
    : public ::testing::TestWithParam<std::tuple<int, int, double>> {};

TEST_P(GlobalMapperAtResolution, AgreesWithTheIncrementalMapper) {
  const auto [width, height, focal] = GetParam();
  auto data =
      MakeSyntheticMapperInput(SceneOptions(width, height, focal), 0.01);
  const MapperResult global =
      RunGlobalMapper(data.input, MapperOptions(), GlobalMapperOptions());
  const MapperResult incremental =
      RunIncrementalMapper(data.input, MapperOptions());
  ASSERT_EQ(global.models.size(), 1u);
  EXPECT_TRUE(global.unregistered.empty());
  const Reconstruction& rec = global.models[0].reconstruction;
  EXPECT_EQ(rec.NumRegisteredImages(), data.input.images.size());
  EXPECT_LT(rec.RmsReprojectionError(), 1.0);
  EXPECT_GT(rec.points().size(), 3000u);
  const PoseEvaluation g = Evaluate(global, data);
  const PoseEvaluation i = Evaluate(incremental, data);
  std::cout << width << "x" << height << ": global median "
            << g.median_rotation_deg << " deg / " << g.median_position
            << ", incremental " << i.median_rotation_deg << " deg / "
            << i.median_position << " (extent " << g.scene_extent << ")\n"
            << "origin: " << global.models[0].origin << "\n";
  EXPECT_LT(g.max_rotation_deg, 0.1);
  EXPECT_LT(g.max_position, 0.005 * g.scene_extent);
  EXPECT_LE(g.median_rotation_deg, 1.1 * i.median_rotation_deg + 1e-3);
  EXPECT_LE(g.median_position, 1.1 * i.median_position + 1e-4 * g.scene_extent);
  EXPECT_EQ(global.models[0].final_ba.uncertainty.size(),
            data.input.images.size());
  EXPECT_TRUE(global.fallback_to_incremental.empty());
}

// Internet photos without EXIF: every camera's focal length a guess, off
// by up to 25% either way. The pairs' rotations, taken from essential
// matrices made with those guesses, do not close their triangles, so the
// global mapper hands the input to the incremental mapper, which refines
// each focal length as it registers: every image in one model. At both
// resolutions (the test is on the share of triangles, not on pixels).
TEST_P(GlobalMapperAtResolution, GuessedFocalLengthsGoToTheIncrementalMapper) {
  const auto [width, height, focal] = GetParam();
  auto data =
      MakeSyntheticMapperInput(SceneOptions(width, height, focal), 0.01);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> factor(0.8, 1.25);
  for (auto& [id, camera] : data.input.cameras) {
    camera.params[0] = camera.params[1] = focal * factor(rng);
    data.input.prior_focal_known[id] = false;
  }
  EXPECT_EQ(ResolveMapperChoice(MapperChoice::kAuto, data.input),
            MapperChoice::kIncremental);
  std::vector<std::string> notes;
  MapperCallbacks callbacks;
  callbacks.on_note = [&](const std::string& text) { notes.push_back(text); };
  const MapperResult global = RunGlobalMapper(data.input, MapperOptions(),
                                              GlobalMapperOptions(), callbacks);
  std::cout << width << "x" << height << ": " << global.fallback_to_incremental
            << "\n";
  EXPECT_NE(global.fallback_to_incremental.find("triangles of pairs closed"),
            std::string::npos);
  EXPECT_TRUE(AnyNoteSays(notes, "the incremental mapper takes all 16 images"));
  ASSERT_EQ(global.models.size(), 1u);
  EXPECT_EQ(global.models[0].reconstruction.NumRegisteredImages(),
            data.input.images.size());
  const PoseEvaluation g = Evaluate(global, data);
  EXPECT_LT(g.median_rotation_deg, 0.1);
}

// Only pairs of images at most 2 apart in id order matched (as retrieval
// matches the nearest few), chained pairs (track closure) between every
// two other images that share 15 tracks, each with its true rotation
// turned 3 degrees (40 px at the image, beyond the 20 px loop gate: the
// wide baselines and few correspondences of far pairs, made worse). As
// edges they would open most triangles and send the input to the
// incremental mapper; they are no edges, and add no track, so the global
// mapper gives the model it gives without them, to the bit. At both
// resolutions.
TEST_P(GlobalMapperAtResolution, ChainedPairsLeaveTheModelAsItIs) {
  const auto [width, height, focal] = GetParam();
  auto data =
      MakeSyntheticMapperInput(SceneOptions(width, height, focal), 0.01);
  std::vector<MapperPair> near;
  for (const MapperPair& p : data.input.pairs) {
    if (p.image_id2 - p.image_id1 <= 2) near.push_back(p);
  }
  data.input.pairs = near;
  const MapperResult matched_only =
      RunGlobalMapper(data.input, MapperOptions(), GlobalMapperOptions());
  const TrackSet tracks = BuildTracks(data.input);
  std::set<std::pair<ImageId, ImageId>> matched;
  for (const MapperPair& p : data.input.pairs) {
    matched.emplace(p.image_id1, p.image_id2);
  }
  std::map<std::pair<ImageId, ImageId>, std::vector<FeatureMatch>> shared;
  for (const auto& track : tracks.tracks) {
    for (size_t i = 0; i < track.size(); ++i) {
      for (size_t j = i + 1; j < track.size(); ++j) {
        if (track[i].image_id == track[j].image_id) continue;
        const std::pair<ImageId, ImageId> key(track[i].image_id,
                                              track[j].image_id);
        if (matched.count(key) == 0) {
          shared[key].push_back({track[i].point2d_idx, track[j].point2d_idx});
        }
      }
    }
  }
  std::map<ImageId, const GroundTruthPose*> truth;
  for (const MapperImage& image : data.input.images) {
    truth[image.image_id] = &data.truth.at(image.name);
  }
  std::mt19937 rng(11);
  std::normal_distribution<double> axis(0, 1);
  size_t num_chained = 0;
  for (auto& [key, correspondences] : shared) {
    if (correspondences.size() < 15) continue;
    MapperPair pair;
    pair.image_id1 = key.first;
    pair.image_id2 = key.second;
    pair.geometry.type = TwoViewGeometryType::kCalibrated;
    pair.geometry.inlier_matches = correspondences;
    pair.geometry.risks = kRiskChained;
    pair.geometry.has_relative_pose = true;
    const Eigen::Vector3d turn =
        Eigen::Vector3d(axis(rng), axis(rng), axis(rng)).normalized();
    pair.geometry.R = Eigen::AngleAxisd(3 * M_PI / 180, turn) *
                      truth[key.second]->world_to_camera *
                      truth[key.first]->world_to_camera.transpose();
    const Eigen::Vector3d t =
        truth[key.second]->world_to_camera *
        (truth[key.first]->center - truth[key.second]->center);
    pair.geometry.t = t.normalized();
    data.input.pairs.push_back(pair);
    ++num_chained;
  }
  std::cout << width << "x" << height << ": " << matched.size()
            << " matched pairs, " << num_chained << " chained\n";
  // As edges, most triangles would stay open (the rule that sends guessed
  // focal lengths to the incremental mapper).
  MapperInput as_matched = data.input;
  for (MapperPair& p : as_matched.pairs) p.geometry.risks = kRiskNone;
  const ViewGraphEdges all = RelativeRotationsOf(as_matched, 4.0, 1, 0);
  const CycleCheckResult loops = CheckTriangles(
      all.rotations,
      std::vector<double>(all.rotations.size(), 20 / focal * 180 / M_PI));
  ASSERT_LT(2 * loops.closed_triangles, loops.triangles);
  std::vector<std::string> notes;
  MapperCallbacks callbacks;
  callbacks.on_note = [&](const std::string& text) { notes.push_back(text); };
  const MapperResult global = RunGlobalMapper(data.input, MapperOptions(),
                                              GlobalMapperOptions(), callbacks);
  EXPECT_TRUE(global.fallback_to_incremental.empty())
      << global.fallback_to_incremental;
  ASSERT_EQ(global.models.size(), 1u);
  EXPECT_EQ(global.models[0].reconstruction.NumRegisteredImages(),
            data.input.images.size());
  // The same tracks: chained pairs' correspondences join nothing.
  EXPECT_EQ(BuildTracks(data.input).tracks.size(), tracks.tracks.size());
  EXPECT_EQ(RelativeRotationsOf(data.input, 4.0, 1, 0).chained_left_out,
            num_chained);
  ASSERT_EQ(matched_only.models.size(), 1u);
  const Reconstruction& with = global.models[0].reconstruction;
  const Reconstruction& without = matched_only.models[0].reconstruction;
  EXPECT_EQ(with.points().size(), without.points().size());
  for (const auto& [id, image] : with.images()) {
    const Image& other = without.images().at(id);
    EXPECT_EQ(image.pose.Rotation(), other.pose.Rotation()) << id;
    EXPECT_EQ(image.pose.Center(), other.pose.Center()) << id;
  }
  EXPECT_LT(Evaluate(global, data).max_rotation_deg, 0.1);
}

INSTANTIATE_TEST_SUITE_P(TwoResolutions, GlobalMapperAtResolution,
                         ::testing::Values(std::make_tuple(1024, 768, 800.0),
                                           std::make_tuple(4000, 3000,
                                                           3200.0)));

// A long street (a chain of images with tracks of about five): the
// positioning starts from the pairs' spanning tree, so the chain keeps its
// shape. From GLOMAP's random start this layout drifted to 0.73% of the
// street's length at 300 images (17.9% at 1,000) against the incremental
// mapper's 0.03%.
TEST(GlobalMapper, KeepsALongStreetStraight) {
  SyntheticSceneOptions o = SceneOptions(1024, 768, 800);
  o.num_cameras = 300;
  o.num_points = 300 * 150;
  o.seed = 1;
  auto data = MakeSyntheticMapperInput(o, 0.02, 1);
  MapperOptions options;
  EstimateMissingRelativePoses(&data.input, options.init_max_error_px, 2, 1);
  const MapperResult global =
      RunGlobalMapper(data.input, options, GlobalMapperOptions());
  ASSERT_EQ(global.models.size(), 1u);
  EXPECT_EQ(global.models[0].reconstruction.NumRegisteredImages(), 300u);
  const PoseEvaluation g = Evaluate(global, data);
  std::cout << "street of 300: median " << g.median_rotation_deg
            << " deg, position " << 100 * g.median_position / g.scene_extent
            << "% of its length\n";
  EXPECT_LT(g.median_rotation_deg, 0.1);
  EXPECT_LT(g.median_position, 0.001 * g.scene_extent);
  // As close as the incremental mapper on the same tracks: the bend a
  // positioned chain starts with must be adjusted out, not left where a
  // loose stopping rule ends the adjustment (at 1e-5 it stopped at 6x the
  // incremental mapper's error).
  const MapperResult incremental = RunIncrementalMapper(data.input, options);
  const PoseEvaluation i = Evaluate(incremental, data);
  std::cout << "incremental: median " << i.median_rotation_deg << " deg\n";
  EXPECT_LT(g.median_rotation_deg, 1.5 * i.median_rotation_deg);
}

TEST(GlobalMapper, DisconnectedViewGraphGivesTwoModels) {
  auto first = MakeSyntheticMapperInput(SceneOptions(1024, 768, 800), 0.0);
  SyntheticSceneOptions other = SceneOptions(1024, 768, 800);
  other.num_cameras = 8;
  other.seed = 21;
  auto second = MakeSyntheticMapperInput(other, 0.0);
  MapperInput input = first.input;
  AppendDisjointScene(second.input, "other_", &input);
  const MapperResult result =
      RunGlobalMapper(input, MapperOptions(), GlobalMapperOptions());
  ASSERT_EQ(result.models.size(), 2u);
  EXPECT_EQ(result.models[0].reconstruction.NumRegisteredImages(), 16u);
  EXPECT_EQ(result.models[1].reconstruction.NumRegisteredImages(), 8u);
}

// Tracks of two views only: nothing for global positioning (it needs three
// rays a point), so the incremental mapper takes the part: the result is
// the incremental mapper's on the same input (here pairs of images that no
// mapper can chain: two-view tracks give PnP nothing to register with).
TEST(GlobalMapper, APartItCannotPlaceGoesToTheIncrementalMapper) {
  SyntheticSceneOptions o = SceneOptions(1024, 768, 800);
  o.num_cameras = 8;
  o.max_observations_per_point = 2;
  o.mean_track_length = 2;
  auto data = MakeSyntheticMapperInput(o, 0.0);
  std::vector<std::string> notes;
  MapperCallbacks callbacks;
  callbacks.on_note = [&](const std::string& text) { notes.push_back(text); };
  const MapperResult global = RunGlobalMapper(data.input, MapperOptions(),
                                              GlobalMapperOptions(), callbacks);
  const MapperResult incremental =
      RunIncrementalMapper(data.input, MapperOptions());
  EXPECT_TRUE(
      AnyNoteSays(notes, "the incremental mapper takes these 8 images"));
  EXPECT_EQ(global.models.size(), incremental.models.size());
  EXPECT_EQ(global.unregistered, incremental.unregistered);
}

TEST(GlobalMapper, IsDeterministic) {
  auto data = MakeSyntheticMapperInput(SceneOptions(1024, 768, 800), 0.01);
  const MapperResult a = RunGlobalMapper(data.input, MapperOptions(), {});
  const MapperResult b = RunGlobalMapper(data.input, MapperOptions(), {});
  ASSERT_EQ(a.models.size(), 1u);
  ASSERT_EQ(b.models.size(), 1u);
  const auto& ra = a.models[0].reconstruction;
  const auto& rb = b.models[0].reconstruction;
  ASSERT_EQ(ra.points().size(), rb.points().size());
  for (const auto& [id, image] : ra.images()) {
    EXPECT_EQ(image.pose.params, rb.image(id).pose.params);
  }
}

TEST(MapperChoice, ParsesAndResolves) {
  EXPECT_EQ(ParseMapperChoice("global"), MapperChoice::kGlobal);
  EXPECT_EQ(ParseMapperChoice("incremental"), MapperChoice::kIncremental);
  EXPECT_EQ(ParseMapperChoice("auto"), MapperChoice::kAuto);
  EXPECT_FALSE(ParseMapperChoice("hierarchical").has_value());
  MapperInput small;
  small.images.resize(10);
  EXPECT_EQ(ResolveMapperChoice(MapperChoice::kGlobal, small),
            MapperChoice::kGlobal);
  EXPECT_EQ(ResolveMapperChoice(MapperChoice::kIncremental, small),
            MapperChoice::kIncremental);
  // auto: the incremental mapper below a hundred images and on a
  // sequence, the global one above.
  EXPECT_EQ(ResolveMapperChoice(MapperChoice::kAuto, small),
            MapperChoice::kIncremental);
  MapperInput large;
  large.images.resize(250);
  large.prior_focal_known[0] = true;  // every image's camera: focal known
  EXPECT_EQ(ResolveMapperChoice(MapperChoice::kAuto, large),
            MapperChoice::kGlobal);
  EXPECT_EQ(ResolveMapperChoice(MapperChoice::kAuto, large, true),
            MapperChoice::kIncremental);
  MapperInput edge = large;
  edge.images.resize(99);
  EXPECT_EQ(ResolveMapperChoice(MapperChoice::kAuto, edge),
            MapperChoice::kIncremental);
  edge.images.resize(100);
  EXPECT_EQ(ResolveMapperChoice(MapperChoice::kAuto, edge),
            MapperChoice::kGlobal);
  EXPECT_EQ(ResolveMapperChoice(MapperChoice::kGlobal, large, true),
            MapperChoice::kGlobal);
  // auto: the incremental mapper when more than a tenth of the images'
  // focal lengths are guesses (a camera each, no EXIF: internet photos).
  MapperInput guessed = large;
  for (size_t i = 0; i < guessed.images.size(); ++i) {
    guessed.images[i].camera_id = static_cast<CameraId>(i % 10);
  }
  for (CameraId c = 0; c < 10; ++c) guessed.prior_focal_known[c] = c != 0;
  EXPECT_DOUBLE_EQ(GuessedFocalShare(guessed), 0.1);
  EXPECT_EQ(ResolveMapperChoice(MapperChoice::kAuto, guessed),
            MapperChoice::kGlobal);
  guessed.prior_focal_known[1] = false;
  EXPECT_EQ(ResolveMapperChoice(MapperChoice::kAuto, guessed),
            MapperChoice::kIncremental);
  guessed.calibration_given[1] = true;  // given intrinsics count as known
  EXPECT_EQ(ResolveMapperChoice(MapperChoice::kAuto, guessed),
            MapperChoice::kGlobal);
  EXPECT_EQ(ResolveMapperChoice(MapperChoice::kGlobal, guessed),
            MapperChoice::kGlobal);
}

}  // namespace
}  // namespace vantage
