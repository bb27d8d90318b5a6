// The mapper on the scenes that used to leave it incomplete: no pair with
// the strict initial-pair thresholds (low texture), an image seen by too
// few points for the normal registration pass, and a folder whose two
// halves are linked too weakly for registration but share 3D points.
#include <gtest/gtest.h>

#include <random>

#include "datasets/synthetic_mapper_input.h"
#include "pipeline/sfm/incremental_mapper.h"

namespace vantage {
namespace {

TEST(MapperCompleteness, InitialPairIsRelaxedOnALowTextureScene) {
  SyntheticSceneOptions o;
  o.num_cameras = 8;
  o.num_points = 180;  // few features: no pair reaches 100 inliers
  o.model = CameraModelId::kPinhole;
  o.noise_px = 0.5;
  o.mean_track_length = 4;
  o.seed = 3;
  const auto data = MakeSyntheticMapperInput(o, 0.02);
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
      EvaluatePoses(RegisteredPosesByName(model.reconstruction), data.truth);
  ASSERT_TRUE(eval.has_value());
  std::cout << model.origin << "; max rotation error " << eval->max_rotation_deg
            << " deg\n";
  EXPECT_LT(eval->max_rotation_deg, 0.5);
  EXPECT_LT(eval->max_position, 0.01 * eval->scene_extent);
}

// Cameras in a row along x, all looking along +z, one pinhole camera
// (1024x768, f 800, times `scale`); points are added with the cameras that see
// them, observed with 0.5 px noise, and every pair of cameras sharing at least
// `min_matches` points becomes a verified pair.
class RowScene {
 public:
  RowScene(int num_cameras, uint32_t seed, double scale = 1)
      : focal_(800 * scale),
        width_(1024 * scale),
        height_(768 * scale),
        rng_(seed) {
    Camera camera;
    camera.camera_id = 1;
    camera.model = CameraModelId::kPinhole;
    camera.width = static_cast<int>(width_);
    camera.height = static_cast<int>(height_);
    camera.params = {focal_, focal_, width_ / 2, height_ / 2};
    input.cameras[1] = camera;
    input.prior_focal_known[1] = true;
    input.calibration_given[1] = true;
    for (int i = 1; i <= num_cameras; ++i) {
      MapperImage image;
      image.image_id = i;
      image.name = "row_" + std::to_string(100 + i) + ".png";
      image.camera_id = 1;
      input.images.push_back(image);
      truth[image.name] = {Eigen::Matrix3d::Identity(), Center(i)};
    }
  }

  static Eigen::Vector3d Center(int i) { return {i - 1.0, 0, 0}; }
  double Uniform() { return unit_(rng_); }

  // Adds the point if every camera in `seen` sees it inside its image.
  bool AddPoint(const Eigen::Vector3d& x, const std::vector<int>& seen) {
    std::vector<Eigen::Vector2d> pixels;
    for (int i : seen) {
      const Eigen::Vector3d p = x - Center(i);
      const Eigen::Vector2d px(focal_ * p.x() / p.z() + width_ / 2,
                               focal_ * p.y() / p.z() + height_ / 2);
      if (!(px.x() > 0 && px.x() < width_ && px.y() > 0 && px.y() < height_)) {
        return false;
      }
      pixels.push_back(px);
    }
    std::vector<uint32_t> index;
    for (size_t k = 0; k < seen.size(); ++k) {
      MapperImage& image = input.images[seen[k] - 1];
      Keypoint kp;
      kp.x = static_cast<float>(pixels[k].x() + noise_(rng_));
      kp.y = static_cast<float>(pixels[k].y() + noise_(rng_));
      index.push_back(static_cast<uint32_t>(image.keypoints.size()));
      image.keypoints.push_back(kp);
    }
    for (size_t a = 0; a < seen.size(); ++a) {
      for (size_t b = a + 1; b < seen.size(); ++b) {
        matches_[{seen[a], seen[b]}].push_back({index[a], index[b]});
      }
    }
    return true;
  }

  // Points around camera `home`, seen by it and its neighbours within
  // `reach` among cameras first..last, 6-10 units away.
  void AddNeighbourhoodPoints(int first, int last, int count, int reach = 2) {
    for (int n = 0; n < count;) {
      const int home = first + static_cast<int>(Uniform() * (last - first + 1));
      std::vector<int> seen;
      for (int i = std::max(first, home - reach);
           i <= std::min(last, home + reach); ++i) {
        seen.push_back(i);
      }
      const Eigen::Vector3d x(Center(home).x() + 3 * Uniform() - 1.5,
                              4 * Uniform() - 2, 6 + 4 * Uniform());
      n += AddPoint(x, seen);
    }
  }

  void MakePairs(size_t min_matches) {
    for (auto& [ids, list] : matches_) {
      if (list.size() < min_matches) continue;
      MapperPair pair;
      pair.image_id1 = ids.first;
      pair.image_id2 = ids.second;
      pair.geometry.type = TwoViewGeometryType::kCalibrated;
      pair.geometry.inlier_matches = list;
      input.pairs.push_back(pair);
    }
  }

  MapperInput input;
  std::map<std::string, GroundTruthPose> truth;

 private:
  double focal_, width_, height_;
  std::mt19937 rng_;
  std::uniform_real_distribution<double> unit_{0, 1};
  std::normal_distribution<double> noise_{0, 0.5};
  std::map<std::pair<int, int>, std::vector<FeatureMatch>> matches_;
};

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
  RowScene scene(12, seed);
  scene.AddNeighbourhoodPoints(1, 6, 700);
  scene.AddNeighbourhoodPoints(7, 12, 700);
  // The clump: 0.4 units across, 9 units away, between the two halves.
  for (int n = 0; n < 24;) {
    const Eigen::Vector3d x(6.0 + 0.4 * scene.Uniform(), 0.4 * scene.Uniform(),
                            9 + 0.4 * scene.Uniform());
    n += scene.AddPoint(x, n < 12 ? std::vector<int>{5, 6, 7, 8}
                                  : std::vector<int>{5, 6, 9, 10});
  }
  scene.MakePairs(12);
  return {scene.input, scene.truth};
}

// Eight cameras; the last sees only 22 points of the others' scene, spread
// over its whole image (each also seen by cameras 6 and 7). The normal
// pass (30 inliers) cannot place it; the retry pass, once the model stops
// growing, registers it with its fewer but well-spread inliers, and it
// sits where it belongs. The same at 1024 and 4096 px: the pass's gates
// are pixels of feature noise and a share of the image.
class RelaxedPass : public ::testing::TestWithParam<double> {};

TEST_P(RelaxedPass, AnImageSeenByFewPointsIsRegisteredByTheRetry) {
  RowScene scene(8, 5, GetParam());
  scene.AddNeighbourhoodPoints(1, 7, 900);
  for (int n = 0; n < 22;) {
    // Over the last camera's frustum at 6-10 units: the whole image.
    const double z = 6 + 4 * scene.Uniform();
    const Eigen::Vector3d x(
        RowScene::Center(8).x() + (scene.Uniform() - 0.5) * 1.1 * z * 0.64,
        (scene.Uniform() - 0.5) * 0.9 * z * 0.48, z);
    n += scene.AddPoint(x, {6, 7, 8});
  }
  scene.MakePairs(12);
  const MapperOptions options;
  ASSERT_LT(22, options.registration.min_inliers);
  ASSERT_GE(22, options.relaxed_registration.min_inliers);
  const MapperResult result = RunIncrementalMapper(scene.input, options);
  for (const auto& [id, why] : result.unregistered) {
    std::cout << "unregistered " << id << ": " << why << "\n";
  }
  ASSERT_EQ(result.models.size(), 1u);
  const MapperModel& model = result.models[0];
  EXPECT_EQ(model.reconstruction.NumRegisteredImages(), 8u);
  EXPECT_EQ(model.relaxed_registrations, 1);
  const auto eval =
      EvaluatePoses(RegisteredPosesByName(model.reconstruction), scene.truth);
  ASSERT_TRUE(eval.has_value());
  std::cout << "max rotation error " << eval->max_rotation_deg
            << " deg, max position error " << eval->max_position << " of "
            << eval->scene_extent << "\n";
  EXPECT_LT(eval->max_rotation_deg, 0.5);
  EXPECT_LT(eval->max_position, 0.01 * eval->scene_extent);

  // With the retry pass asking what the normal pass asks, it stays out.
  MapperOptions unrelaxed = options;
  unrelaxed.relaxed_registration = options.registration;
  const MapperResult strict = RunIncrementalMapper(scene.input, unrelaxed);
  ASSERT_EQ(strict.models.size(), 1u);
  EXPECT_EQ(strict.models[0].reconstruction.NumRegisteredImages(), 7u);
  EXPECT_EQ(strict.unregistered.count(8), 1u);
}

INSTANTIATE_TEST_SUITE_P(MapperCompleteness, RelaxedPass,
                         ::testing::Values(1.0, 4.0));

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
      EvaluatePoses(RegisteredPosesByName(model.reconstruction), data.truth);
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
