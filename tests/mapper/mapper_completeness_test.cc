// The mapper on the scenes that used to leave it incomplete: no pair with
// the strict initial-pair thresholds (low texture), and a folder whose two
// halves are linked too weakly for registration but share 3D points.
#include <gtest/gtest.h>

#include <random>

#include "pipeline/incremental_mapper.h"
#include "tests/mapper/synthetic_input.h"

namespace vantage {
namespace {

std::map<std::string, Pose> EstimatedPoses(const Reconstruction& rec) {
  std::map<std::string, Pose> poses;
  for (const auto& [id, image] : rec.images()) poses[image.name] = image.pose;
  return poses;
}

TEST(MapperCompleteness, InitialPairIsRelaxedOnALowTextureScene) {
  SyntheticSceneOptions o;
  o.num_cameras = 8;
  o.num_points = 180;  // few features: no pair reaches 100 inliers
  o.model = CameraModelId::kPinhole;
  o.noise_px = 0.5;
  o.mean_track_length = 4;
  o.seed = 3;
  const auto data = testing::MakeSyntheticMapperInput(o, 0.02);
  const MapperOptions options;
  size_t most = 0;
  for (const MapperPair& pair : data.input.pairs) {
    most = std::max(most, pair.geometry.inlier_matches.size());
  }
  ASSERT_LT(most, static_cast<size_t>(options.init_min_inliers))
      << "the scene must not meet the strict thresholds";
  std::vector<std::string> notes;
  MapperCallbacks callbacks;
  callbacks.on_note = [&](const std::string& n) { notes.push_back(n); };
  const MapperResult result =
      RunIncrementalMapper(data.input, options, callbacks);
  ASSERT_EQ(result.models.size(), 1u);
  const MapperModel& model = result.models[0];
  EXPECT_EQ(model.reconstruction.NumRegisteredImages(), 8u);
  EXPECT_GT(model.init_relaxation, 0);
  // The log says which thresholds the model started from.
  ASSERT_FALSE(notes.empty());
  EXPECT_NE(notes[0].find("relaxation"), std::string::npos) << notes[0];
  EXPECT_NE(model.origin.find("inliers"), std::string::npos) << model.origin;
  const auto eval =
      EvaluatePoses(EstimatedPoses(model.reconstruction), data.truth);
  ASSERT_TRUE(eval.has_value());
  std::cout << model.origin << "; max rotation error " << eval->max_rotation_deg
            << " deg\n";
  EXPECT_LT(eval->max_rotation_deg, 0.5);
  EXPECT_LT(eval->max_position, 0.01 * eval->scene_extent);
}

// Twelve cameras in a row looking the same way; the first six and the last
// six see scenes of their own, and 24 points in one small clump are seen
// by cameras 5-8 and 5-6, 9-10: each of cameras 7-10 sees 12 to 24 points
// of the first half's model, bunched in one spot of its image, so neither
// the normal PnP pass (30 inliers) nor the relaxed one (a spread over the
// image) may register it. The second half makes a model of its own; the
// clump's points, shared through their tracks, align the two.
struct WeakLink {
  MapperInput input;
  std::map<std::string, GroundTruthPose> truth;
};

WeakLink MakeWeakLink(uint32_t seed) {
  constexpr double kFocal = 800, kWidth = 1024, kHeight = 768;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> unit(0, 1);
  std::normal_distribution<double> noise(0, 0.5);
  WeakLink w;
  Camera camera;
  camera.camera_id = 1;
  camera.model = CameraModelId::kPinhole;
  camera.width = static_cast<int>(kWidth);
  camera.height = static_cast<int>(kHeight);
  camera.params = {kFocal, kFocal, kWidth / 2, kHeight / 2};
  w.input.cameras[1] = camera;
  w.input.prior_focal_known[1] = true;
  w.input.calibration_given[1] = true;
  auto center = [](int i) { return Eigen::Vector3d(i - 1.0, 0, 0); };
  for (int i = 1; i <= 12; ++i) {
    MapperImage image;
    image.image_id = i;
    image.name = "weak_" + std::to_string(100 + i) + ".png";
    image.camera_id = 1;
    w.input.images.push_back(image);
    w.truth[image.name] = {Eigen::Matrix3d::Identity(), center(i)};
  }
  auto project = [&](const Eigen::Vector3d& x, int i, Eigen::Vector2d* px) {
    const Eigen::Vector3d p = x - center(i);
    *px = {kFocal * p.x() / p.z() + kWidth / 2,
           kFocal * p.y() / p.z() + kHeight / 2};
    return px->x() > 0 && px->x() < kWidth && px->y() > 0 && px->y() < kHeight;
  };
  std::map<std::pair<int, int>, std::vector<FeatureMatch>> matches;
  auto add_point = [&](const Eigen::Vector3d& x, const std::vector<int>& seen) {
    std::vector<Eigen::Vector2d> pixels;
    for (int i : seen) {
      Eigen::Vector2d px;
      if (!project(x, i, &px)) return false;
      pixels.push_back(px);
    }
    std::vector<uint32_t> index;
    for (size_t k = 0; k < seen.size(); ++k) {
      MapperImage& image = w.input.images[seen[k] - 1];
      Keypoint kp;
      kp.x = static_cast<float>(pixels[k].x() + noise(rng));
      kp.y = static_cast<float>(pixels[k].y() + noise(rng));
      index.push_back(static_cast<uint32_t>(image.keypoints.size()));
      image.keypoints.push_back(kp);
    }
    for (size_t a = 0; a < seen.size(); ++a) {
      for (size_t b = a + 1; b < seen.size(); ++b) {
        matches[{seen[a], seen[b]}].push_back({index[a], index[b]});
      }
    }
    return true;
  };
  for (int half = 0; half < 2; ++half) {
    const int first = 1 + 6 * half, last = first + 5;
    for (int n = 0; n < 700;) {
      const int home = first + static_cast<int>(unit(rng) * 6);
      std::vector<int> seen;
      for (int i = std::max(first, home - 2); i <= std::min(last, home + 2);
           ++i) {
        seen.push_back(i);
      }
      const Eigen::Vector3d x(center(home).x() + 3 * unit(rng) - 1.5,
                              4 * unit(rng) - 2, 6 + 4 * unit(rng));
      n += add_point(x, seen);
    }
  }
  // The clump: 0.4 units across, 9 units away, between the two halves.
  for (int n = 0; n < 24;) {
    const Eigen::Vector3d x(6.0 + 0.4 * unit(rng), 0.4 * unit(rng),
                            9 + 0.4 * unit(rng));
    n += add_point(x, n < 12 ? std::vector<int>{5, 6, 7, 8}
                             : std::vector<int>{5, 6, 9, 10});
  }
  for (auto& [ids, list] : matches) {
    if (list.size() < 12) continue;
    MapperPair pair;
    pair.image_id1 = ids.first;
    pair.image_id2 = ids.second;
    pair.geometry.type = TwoViewGeometryType::kCalibrated;
    pair.geometry.inlier_matches = list;
    w.input.pairs.push_back(pair);
  }
  return w;
}

TEST(MapperCompleteness, AModelSplitByAWeakLinkIsMergedBack) {
  const WeakLink data = MakeWeakLink(11);
  std::vector<std::string> notes;
  MapperCallbacks callbacks;
  callbacks.on_note = [&](const std::string& n) { notes.push_back(n); };
  const MapperResult result =
      RunIncrementalMapper(data.input, MapperOptions(), callbacks);
  for (const std::string& n : notes) std::cout << n << "\n";
  for (const auto& [id, why] : result.unregistered) {
    std::cout << "unregistered " << id << ": " << why << "\n";
  }
  ASSERT_EQ(result.models.size(), 1u);
  const MapperModel& model = result.models[0];
  EXPECT_EQ(model.reconstruction.NumRegisteredImages(), 12u);
  ASSERT_EQ(model.merges.size(), 1u) << "the halves must have been merged";
  const auto eval =
      EvaluatePoses(EstimatedPoses(model.reconstruction), data.truth);
  ASSERT_TRUE(eval.has_value());
  std::cout << model.merges[0] << "; max rotation error "
            << eval->max_rotation_deg << " deg, max position error "
            << eval->max_position << " of " << eval->scene_extent << "\n";
  // The halves hang together by one clump 0.4 units across: their
  // relative rotation is pinned to a few tenths of a degree, not better.
  EXPECT_LT(eval->max_rotation_deg, 1.0);
  EXPECT_LT(eval->max_position, 0.02 * eval->scene_extent);
}

TEST(MapperCompleteness, WithoutTheSharedPointsTheHalvesStayApart) {
  WeakLink data = MakeWeakLink(11);
  // Drop every pair across the halves: nothing links them any more.
  std::vector<MapperPair> kept;
  for (const MapperPair& pair : data.input.pairs) {
    if ((pair.image_id1 <= 6) == (pair.image_id2 <= 6)) kept.push_back(pair);
  }
  data.input.pairs = kept;
  const MapperResult result = RunIncrementalMapper(data.input, MapperOptions());
  ASSERT_EQ(result.models.size(), 2u);
  EXPECT_EQ(result.models[0].reconstruction.NumRegisteredImages(), 6u);
  EXPECT_EQ(result.models[1].reconstruction.NumRegisteredImages(), 6u);
  EXPECT_TRUE(result.models[0].merges.empty());
}

}  // namespace
}  // namespace vantage
