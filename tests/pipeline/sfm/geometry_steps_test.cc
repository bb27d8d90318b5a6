// The mapper's geometric steps on synthetic truth: track building,
// triangulation and absolute pose.
#include <gtest/gtest.h>

#include <opencv2/core.hpp>

#include <Eigen/Geometry>
#include <random>

#include "pipeline/sfm/absolute_pose.h"
#include "pipeline/sfm/track_builder.h"
#include "pipeline/sfm/triangulation.h"

namespace vantage {
namespace {

Camera TestCamera() {
  Camera c;
  c.camera_id = 1;
  c.model = CameraModelId::kPinhole;
  c.width = 1000;
  c.height = 800;
  c.params = {900, 900, 500, 400};
  return c;
}

Pose RandomPose(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1, 1);
  Pose p;
  for (int i = 0; i < 3; ++i) p.params[i] = 0.2 * u(rng);
  for (int i = 3; i < 6; ++i) p.params[i] = u(rng);
  return p;
}

// Images 1 .. count, ten keypoints each along a row, no pairs yet.
MapperInput ImagesOfTenKeypoints(ImageId count) {
  MapperInput input;
  for (ImageId id = 1; id <= count; ++id) {
    MapperImage image;
    image.image_id = id;
    image.keypoints.resize(10);
    for (int k = 0; k < 10; ++k) image.keypoints[k].x = 10.0f * k;
    input.images.push_back(image);
  }
  return input;
}

void AddPair(ImageId a, ImageId b, std::vector<FeatureMatch> matches,
             MapperInput* input) {
  MapperPair p;
  p.image_id1 = a;
  p.image_id2 = b;
  p.geometry.inlier_matches = std::move(matches);
  input->pairs.push_back(p);
}

TEST(TrackBuilder,
     ChainsMatchesAndLeavesOutMatchesThatJoinTwoKeypointsOfAnImage) {
  MapperInput input = ImagesOfTenKeypoints(3);
  auto pair = [&input](ImageId a, ImageId b, std::vector<FeatureMatch> m) {
    AddPair(a, b, std::move(m), &input);
  };
  // Track A: 1:0 - 2:0 - 3:0. Track B: 1:1 - 2:1 - 3:1. A weak pair's
  // wrong match 3:1 - 1:2 would put keypoints 1 and 2 of image 1 in one
  // track, and 3:0 - 1:1 would merge A and B: both are left out, whatever
  // the order of the pairs.
  pair(1, 3, {{2, 1}, {1, 0}});
  pair(1, 2, {{0, 0}, {1, 1}, {5, 5}});
  pair(2, 3, {{0, 0}, {1, 1}, {6, 6}});
  const TrackSet tracks = BuildTracks(input);
  ASSERT_EQ(tracks.tracks.size(), 4u);
  EXPECT_EQ(tracks.num_inconsistent_split, 1u);
  EXPECT_EQ(tracks.num_conflicting_matches, 2u);
  const std::vector<TrackElement> a = {{1, 0}, {2, 0}, {3, 0}};
  const std::vector<TrackElement> b = {{1, 1}, {2, 1}, {3, 1}};
  auto same = [](const std::vector<TrackElement>& x,
                 const std::vector<TrackElement>& y) {
    if (x.size() != y.size()) return false;
    for (size_t i = 0; i < x.size(); ++i) {
      if (x[i].image_id != y[i].image_id ||
          x[i].point2d_idx != y[i].point2d_idx) {
        return false;
      }
    }
    return true;
  };
  EXPECT_TRUE(same(tracks.tracks[0], a));  // ordered by first element
  EXPECT_TRUE(same(tracks.tracks[1], b));
  EXPECT_EQ(tracks.Find(1, 2), nullptr);
  ASSERT_NE(tracks.Find(3, 0), nullptr);
  EXPECT_EQ(*tracks.Find(3, 0), *tracks.Find(1, 0));
  EXPECT_EQ(*tracks.Find(3, 1), *tracks.Find(1, 1));
  // No track holds two keypoints of one image.
  for (const auto& track : tracks.tracks) {
    for (size_t i = 1; i < track.size(); ++i) {
      EXPECT_LT(track[i - 1].image_id, track[i].image_id);
    }
  }
}

// A wrong match met before the right one (first in the strongest pair)
// still loses to it: the right match closes triangles with the track's
// other views, the wrong one none.
TEST(TrackBuilder, AMatchSupportedByTheTracksOtherViewsWinsOverAWrongOne) {
  MapperInput input = ImagesOfTenKeypoints(4);
  auto pair = [&input](ImageId a, ImageId b, std::vector<FeatureMatch> m) {
    AddPair(a, b, std::move(m), &input);
  };
  // Track A: keypoint 0 in all four images, every pair matched; pair
  // (1, 2) also holds the wrong 1:2 - 2:0, first, and is the strongest.
  pair(1, 2, {{2, 0}, {0, 0}, {7, 7}, {8, 8}, {9, 9}});
  pair(1, 3, {{0, 0}});
  pair(1, 4, {{0, 0}});
  pair(2, 3, {{0, 0}});
  pair(2, 4, {{0, 0}});
  pair(3, 4, {{0, 0}});
  const TrackSet tracks = BuildTracks(input);
  ASSERT_NE(tracks.Find(1, 0), nullptr);
  const auto& a = tracks.tracks[*tracks.Find(1, 0)];
  ASSERT_EQ(a.size(), 4u);
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].image_id, i + 1);
    EXPECT_EQ(a[i].point2d_idx, 0u);
  }
  EXPECT_EQ(tracks.Find(1, 2), nullptr);
  EXPECT_EQ(tracks.num_inconsistent_split, 1u);
  EXPECT_EQ(tracks.num_conflicting_matches, 1u);
}

// Two orientations of one location in each image, matched twin to twin,
// make one track (not two points on top of each other), and the twins do
// not count as an inconsistency.
TEST(TrackBuilder, OrientationTwinsAreOneTrack) {
  MapperInput input;
  for (ImageId id = 1; id <= 2; ++id) {
    MapperImage image;
    image.image_id = id;
    image.keypoints.resize(4);
    for (int k = 0; k < 4; ++k) image.keypoints[k].x = 10.0f * k;
    image.keypoints[3] = image.keypoints[1];  // twin of 1
    image.keypoints[3].orientation = 2.0f;
    input.images.push_back(image);
  }
  MapperPair p;
  p.image_id1 = 1;
  p.image_id2 = 2;
  p.geometry.inlier_matches = {{0, 0}, {1, 1}, {3, 3}};
  input.pairs.push_back(p);
  const TrackSet tracks = BuildTracks(input);
  ASSERT_EQ(tracks.tracks.size(), 2u);
  EXPECT_EQ(tracks.num_inconsistent_split, 0u);
  ASSERT_NE(tracks.Find(1, 1), nullptr);
  EXPECT_EQ(*tracks.Find(1, 1), *tracks.Find(2, 1));
  EXPECT_EQ(tracks.Find(1, 3), nullptr);  // the twin stands behind keypoint 1
}

// A chained pair's correspondences (track closure) are the tracks' own:
// the track builder leaves them out, so a chained pair never makes or
// joins a track, whatever it holds.
TEST(TrackBuilder, ChainedPairsMakeNoTracks) {
  MapperInput input = ImagesOfTenKeypoints(3);
  AddPair(1, 2, {{0, 0}}, &input);
  AddPair(1, 3, {{0, 0}, {1, 1}}, &input);
  input.pairs.back().geometry.risks = kRiskChained;
  const TrackSet tracks = BuildTracks(input);
  ASSERT_EQ(tracks.tracks.size(), 1u);
  EXPECT_EQ(tracks.tracks[0].size(), 2u);  // 1 and 2, not 3
  EXPECT_EQ(tracks.Find(3, 0), nullptr);
  EXPECT_EQ(tracks.Find(1, 1), nullptr);
}

TEST(Triangulation, DltIsExactWithoutNoiseAndChecksRejectBadPoints) {
  std::mt19937 rng(3);
  Reconstruction rec;
  rec.AddCamera(TestCamera());
  const Eigen::Vector3d point(0.3, -0.2, 6);
  std::vector<TrackElement> elements;
  for (int i = 0; i < 4; ++i) {
    Image image;
    image.camera_id = 1;
    image.pose.params = {0, 0.05 * i, 0, -0.5 * i, 0, 0};
    const ImageId id = rec.AddImage(image);
    const auto pixel = rec.Project(rec.image(id), point);
    ASSERT_TRUE(pixel.has_value());
    rec.AddObservation(id, *pixel, kNoPoint3D);
    elements.push_back({id, 0});
  }
  TriangulationOptions options;
  const auto tri = TriangulateTrack(rec, elements, options);
  ASSERT_TRUE(tri.has_value());
  EXPECT_LT((tri->xyz - point).norm(), 1e-9);
  EXPECT_EQ(tri->accepted.size(), 4u);
  // A wrong observation in one view is left out of the accepted views.
  rec.mutable_images().at(elements[3].image_id).observations[0].xy +=
      Eigen::Vector2d(40, 0);
  const auto with_outlier = TriangulateTrack(rec, elements, options);
  ASSERT_TRUE(with_outlier.has_value());
  EXPECT_EQ(with_outlier->accepted.size(), 3u);
  // Two views from almost the same place: too small an angle.
  options.min_angle_deg = 30;
  EXPECT_FALSE(TriangulateTrack(rec, elements, options).has_value());
}

// The search over pairs of views (when the all-views point leaves some
// out) finds the agreeing views among noisy ones with two wrong views of
// seven, for a camera looking down +z and for a BAL camera looking down
// -z, at a small and a large image: each pair's proposal is where its two
// lines of sight pass closest, so it must not depend on the direction the
// camera looks or on the pixel scale.
TEST(Triangulation, PairSearchKeepsTheAgreeingViewsForEitherLookDirection) {
  for (const bool bal : {false, true}) {
    for (const double focal : {500.0, 3200.0}) {
      std::mt19937 rng(11);
      std::normal_distribution<double> noise(0, 0.5);
      Reconstruction rec;
      Camera camera;
      camera.camera_id = 1;
      if (bal) {
        camera.model = CameraModelId::kBal;
        camera.params = {focal, 0, 0};
      } else {
        camera.model = CameraModelId::kPinhole;
        camera.params = {focal, focal, focal * 0.5, focal * 0.4};
      }
      rec.AddCamera(camera);
      // BAL cameras look down -z: the point lies behind the origin there.
      const Eigen::Vector3d point(0.3, -0.2, bal ? -6 : 6);
      std::vector<TrackElement> elements;
      for (int i = 0; i < 7; ++i) {
        Image image;
        image.camera_id = 1;
        image.pose.params = {0, 0.03 * (i - 3), 0, -0.4 * (i - 3), 0, 0};
        const ImageId id = rec.AddImage(image);
        auto pixel = rec.Project(rec.image(id), point);
        ASSERT_TRUE(pixel.has_value());
        *pixel += Eigen::Vector2d(noise(rng), noise(rng));
        // Views 1 and 5 see something else, far outside the 4 px gate.
        if (i == 1) *pixel += Eigen::Vector2d(0.05 * focal, 0);
        if (i == 5) *pixel += Eigen::Vector2d(0, -0.08 * focal);
        rec.AddObservation(id, *pixel, kNoPoint3D);
        elements.push_back({id, 0});
      }
      const auto tri = TriangulateTrack(rec, elements, TriangulationOptions());
      ASSERT_TRUE(tri.has_value()) << "bal " << bal << " focal " << focal;
      EXPECT_EQ(tri->accepted, (std::vector<size_t>{0, 2, 3, 4, 6}))
          << "bal " << bal << " focal " << focal;
      // Half a pixel of noise over 2.4 units of baseline at depth 6.
      EXPECT_LT((tri->xyz - point).norm(), 0.05 * 900 / focal + 0.01);
    }
  }
}

// `count` world points in front of a camera at `truth` and their pixels,
// with Gaussian noise of `noise_px`; three in ten are gross outliers.
struct Correspondences {
  std::vector<Eigen::Vector2d> pixels;
  std::vector<Eigen::Vector3d> points;
};
Correspondences PnPCorrespondences(std::mt19937& rng, const Camera& camera,
                                   const Pose& truth, size_t count,
                                   double noise_px) {
  std::uniform_real_distribution<double> u(-1, 1);
  std::normal_distribution<double> noise(0, noise_px > 0 ? noise_px : 1);
  Reconstruction rec;
  rec.AddCamera(camera);
  Image image;
  image.camera_id = 1;
  image.pose = truth;
  const ImageId id = rec.AddImage(image);
  Correspondences c;
  while (c.points.size() < count) {
    const Eigen::Vector3d cam(2 * u(rng), 1.5 * u(rng), 5 + 2 * u(rng));
    const Eigen::Vector3d world =
        truth.Rotation().transpose() * (cam - truth.Translation());
    auto pixel = rec.Project(rec.image(id), world);
    if (!pixel) continue;
    if (noise_px > 0) *pixel += Eigen::Vector2d(noise(rng), noise(rng));
    if (c.points.size() % 10 < 3) *pixel += Eigen::Vector2d(60 * u(rng), 90);
    c.pixels.push_back(*pixel);
    c.points.push_back(world);
  }
  return c;
}

TEST(AbsolutePose, RecoversThePoseDespiteOutliers) {
  std::mt19937 rng(5);
  const Camera camera = TestCamera();
  const Pose truth = RandomPose(rng);
  auto [pixels, points] = PnPCorrespondences(rng, camera, truth, 300, 0);
  const AbsolutePoseResult r =
      EstimateAbsolutePose(camera, pixels, points, AbsolutePoseOptions());
  ASSERT_TRUE(r.success) << r.failure;
  EXPECT_NEAR(r.inliers.size(), 210u, 5u);
  const Eigen::AngleAxisd diff(r.pose.Rotation() *
                               truth.Rotation().transpose());
  EXPECT_LT(diff.angle() * 180 / M_PI, 1e-3);
  EXPECT_LT((r.pose.Center() - truth.Center()).norm(), 1e-4);
  // Too few correspondences: a clear reason.
  pixels.resize(10);
  points.resize(10);
  const AbsolutePoseResult few =
      EstimateAbsolutePose(camera, pixels, points, AbsolutePoseOptions());
  EXPECT_FALSE(few.success);
  EXPECT_NE(few.failure.find("correspondences"), std::string::npos);
}

// OpenCV's PnP RANSAC also draws from cv::theRNG(), which lives as long as
// the thread: without a seeded scope a registration would depend on what
// the process ran before (a first run and a resumed one gave 42 + 10 and
// 56 images in one model on one internet-like folder). The result must be
// the same whatever that generator's state, and the state left as found.
TEST(AbsolutePose, DoesNotDependOnOrMoveOpenCvsGenerator) {
  std::mt19937 rng(8);
  const Camera camera = TestCamera();
  const Pose truth = RandomPose(rng);
  const auto [pixels, points] =
      PnPCorrespondences(rng, camera, truth, 200, 0.7);
  std::vector<Pose> poses;
  for (uint64_t state : {0xffffffffull, 0x123456789abcdefull}) {
    cv::theRNG().state = state;
    const AbsolutePoseResult r =
        EstimateAbsolutePose(camera, pixels, points, AbsolutePoseOptions());
    ASSERT_TRUE(r.success) << r.failure;
    EXPECT_EQ(cv::theRNG().state, state);
    poses.push_back(r.pose);
  }
  EXPECT_EQ(poses[0].params, poses[1].params);
}

}  // namespace
}  // namespace vantage
