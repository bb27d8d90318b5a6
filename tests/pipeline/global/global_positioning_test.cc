// Global positioning on synthetic layouts with exact rotations: the camera
// centres come back up to a similarity, from a random start.
#include "pipeline/global/global_positioning.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <random>

namespace vantage {
namespace {

struct Layout {
  std::vector<Eigen::Vector3d> centers;
  std::vector<Eigen::Vector3d> points;
  std::vector<PositioningObservation> observations;
};

// Cameras on a circle of radius 10 round a cloud of points (a walk round
// an object); each point seen by the cameras within `view_deg` of it;
// rays with angular noise `noise_deg`, a share `wrong` of them random.
Layout MakeLayout(int cameras, int points, double noise_deg, double wrong,
                  uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> normal(0, 1);
  std::uniform_real_distribution<double> uniform(0, 1);
  Layout l;
  for (int i = 0; i < cameras; ++i) {
    const double a = 2 * M_PI * i / cameras;
    l.centers.emplace_back(10 * std::cos(a), 10 * std::sin(a),
                           0.5 * normal(rng));
  }
  for (int p = 0; p < points; ++p) {
    l.points.emplace_back(3 * normal(rng), 3 * normal(rng), normal(rng));
  }
  for (int p = 0; p < points; ++p) {
    const double azimuth = std::atan2(l.points[p].y(), l.points[p].x());
    for (int i = 0; i < cameras; ++i) {
      const double a = 2 * M_PI * i / cameras;
      double d = std::remainder(a - azimuth, 2 * M_PI);
      if (std::abs(d) > 70 * M_PI / 180) continue;
      PositioningObservation o;
      o.camera = i;
      o.point = p;
      Eigen::Vector3d ray = (l.points[p] - l.centers[i]).normalized();
      const Eigen::Vector3d jitter(normal(rng), normal(rng), normal(rng));
      ray = (ray + noise_deg * M_PI / 180 * jitter).normalized();
      if (uniform(rng) < wrong) {
        ray =
            Eigen::Vector3d(normal(rng), normal(rng), normal(rng)).normalized();
      }
      o.direction = ray;
      l.observations.push_back(o);
    }
  }
  return l;
}

// Cameras along a line one unit apart, all looking the same way (a
// street or a corridor), points 5 to 30 units in front; a point is seen
// by the cameras within 2.5 units of it along the line (tracks of about
// five images): a long chain with short tracks.
Layout MakeChainLayout(int cameras, int points, uint32_t seed,
                       double noise_deg = 0) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> uniform(0, 1);
  std::normal_distribution<double> normal(0, 1);
  Layout l;
  for (int i = 0; i < cameras; ++i) l.centers.emplace_back(i, 0, 0);
  for (int p = 0; p < points; ++p) {
    l.points.emplace_back(-2 + (cameras + 3) * uniform(rng),
                          5 + 25 * uniform(rng), 4 * uniform(rng) - 2);
  }
  for (int p = 0; p < points; ++p) {
    for (int i = 0; i < cameras; ++i) {
      if (std::abs(l.points[p].x() - i) > 2.5) continue;
      PositioningObservation o;
      o.camera = i;
      o.point = p;
      const Eigen::Vector3d jitter(normal(rng), normal(rng), normal(rng));
      o.direction = ((l.points[p] - l.centers[i]).normalized() +
                     noise_deg * M_PI / 180 * jitter)
                        .normalized();
      l.observations.push_back(o);
    }
  }
  return l;
}

// Largest camera-centre error after the best similarity, relative to the
// layout's size (Umeyama's closed form, Eigen).
double RelativeError(const Layout& l, const GlobalPositioningResult& r) {
  const int n = static_cast<int>(l.centers.size());
  Eigen::Matrix3Xd src(3, n), dst(3, n);
  for (int i = 0; i < n; ++i) {
    src.col(i) = r.centers[i];
    dst.col(i) = l.centers[i];
  }
  const Eigen::Matrix4d t = Eigen::umeyama(src, dst, true);
  double worst = 0;
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d mapped =
        t.topLeftCorner<3, 3>() * src.col(i) + t.topRightCorner<3, 1>();
    worst = std::max(worst, (mapped - dst.col(i)).norm());
  }
  return worst / 20.0;  // the circle's diameter
}

// The same, relative to the layout's extent (any layout).
double ErrorOverExtent(const Layout& l, const GlobalPositioningResult& r) {
  double extent = 0;
  for (const Eigen::Vector3d& a : l.centers) {
    for (const Eigen::Vector3d& b : l.centers) {
      extent = std::max(extent, (a - b).norm());
    }
  }
  return RelativeError(l, r) * 20.0 / extent;
}

TEST(GlobalPositioning, RecoversALayoutUpToSimilarityFromARandomStart) {
  const Layout l = MakeLayout(30, 400, 0.05, 0.0, 2);
  const GlobalPositioningResult r = PositionCamerasAndPoints(
      l.centers.size(), l.points.size(), l.observations);
  ASSERT_TRUE(r.usable) << r.message;
  EXPECT_LT(r.final_cost, 1e-3 * r.initial_cost);
  EXPECT_LT(RelativeError(l, r), 0.005);
}

TEST(GlobalPositioning, HoldsWithOneRayInTwentyWrong) {
  const Layout l = MakeLayout(30, 400, 0.05, 0.05, 3);
  const GlobalPositioningResult r = PositionCamerasAndPoints(
      l.centers.size(), l.points.size(), l.observations);
  ASSERT_TRUE(r.usable) << r.message;
  EXPECT_LT(RelativeError(l, r), 0.01);
}

// Our Levenberg-Marquardt against Ceres' on the same problem and start:
// the same minimum (costs within a percent, layouts within the noise).
TEST(GlobalPositioning, NativeSolverReachesCeresMinimum) {
  const Layout l = MakeLayout(30, 400, 0.05, 0.02, 5);
  GlobalPositioningOptions ceres;
  ceres.use_ceres = true;
  const GlobalPositioningResult ours = PositionCamerasAndPoints(
      l.centers.size(), l.points.size(), l.observations);
  const GlobalPositioningResult reference = PositionCamerasAndPoints(
      l.centers.size(), l.points.size(), l.observations, ceres);
  ASSERT_TRUE(ours.usable) << ours.message;
  ASSERT_TRUE(reference.usable) << reference.message;
  std::cout << "ours: " << ours.iterations << " iterations, cost "
            << ours.final_cost << "; Ceres: " << reference.iterations
            << " iterations, cost " << reference.final_cost << "\n";
  EXPECT_NEAR(ours.final_cost, reference.final_cost,
              0.01 * reference.final_cost);
  EXPECT_LT(RelativeError(l, ours), 0.01);
  EXPECT_LT(RelativeError(l, reference), 0.01);
}

// The cameras' mutual directions (a pair's translation) as extra rays:
// exact ones keep the layout exact and the solve converges.
TEST(GlobalPositioning, CameraDirectionsJoinThePointRays) {
  const Layout l = MakeLayout(30, 400, 0.05, 0.0, 6);
  std::vector<CameraDirection> directions;
  for (uint32_t i = 0; i + 1 < l.centers.size(); ++i) {
    CameraDirection d;
    d.observer = i + 1;
    d.target = i;
    d.direction = (l.centers[i] - l.centers[i + 1]).normalized();
    directions.push_back(d);
  }
  const GlobalPositioningResult r = PositionCamerasAndPoints(
      l.centers.size(), l.points.size(), l.observations, {}, directions);
  ASSERT_TRUE(r.usable) << r.message;
  EXPECT_LT(r.final_cost, 1e-3 * r.initial_cost);
  EXPECT_LT(RelativeError(l, r), 0.005);
  // Wrong directions (pointing the other way) cost more: they are used.
  for (CameraDirection& d : directions) d.direction = -d.direction;
  const GlobalPositioningResult wrong = PositionCamerasAndPoints(
      l.centers.size(), l.points.size(), l.observations, {}, directions);
  EXPECT_GT(wrong.final_cost, r.final_cost + 1.0);
}

// A chain unfolds from a random start only if a step that pushes a few
// scales through their bound is shortened rather than rejected (the
// projected line search): without it the damping climbed and the layout
// stayed folded (measured: 71% of the chain's length at 300 images, 0.3%
// with it).
TEST(GlobalPositioning, UnfoldsAChainFromARandomStart) {
  const Layout l = MakeChainLayout(300, 7500, 7, 0.02);
  const GlobalPositioningResult r = PositionCamerasAndPoints(
      l.centers.size(), l.points.size(), l.observations);
  ASSERT_TRUE(r.usable) << r.message;
  EXPECT_LT(ErrorOverExtent(l, r), 0.01);
}

// Given centres (a spanning-tree start) with the chain's shape but
// baselines up to 30% wrong, the points start on their rays and the
// solve lands on the true layout.
TEST(GlobalPositioning, StartsFromGivenCenters) {
  const Layout l = MakeChainLayout(200, 5000, 8);
  std::vector<Eigen::Vector3d> start;
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> stretch(0.7, 1.3);
  double x = 0;
  for (size_t i = 0; i < l.centers.size(); ++i) {
    start.emplace_back(x, 0, 0);
    x += stretch(rng);
  }
  const GlobalPositioningResult r = PositionCamerasAndPoints(
      l.centers.size(), l.points.size(), l.observations, {}, {}, start);
  ASSERT_TRUE(r.usable) << r.message;
  EXPECT_LT(ErrorOverExtent(l, r), 1e-4);
}

TEST(GlobalPositioning, IsDeterministicForASeed) {
  const Layout l = MakeLayout(12, 100, 0.05, 0.0, 4);
  const auto a = PositionCamerasAndPoints(12, 100, l.observations);
  const auto b = PositionCamerasAndPoints(12, 100, l.observations);
  for (int i = 0; i < 12; ++i) EXPECT_EQ(a.centers[i], b.centers[i]);
}

// Our solver on several threads sums in fixed chunks and block rows, so
// any thread count gives the same bits: on the circle (the reduced camera
// system nearly full, factored dense) and on a chain with camera
// directions (banded, factored sparse).
TEST(GlobalPositioning, GivesTheSameBitsOnOneTwoAndThreeThreads) {
  const Layout circle = MakeLayout(30, 400, 0.05, 0.02, 9);
  const Layout chain = MakeChainLayout(120, 3000, 10, 0.02);
  std::vector<CameraDirection> directions;
  for (uint32_t i = 0; i + 1 < chain.centers.size(); i += 7) {
    CameraDirection d;
    d.observer = i;
    d.target = i + 1;
    d.direction = (chain.centers[i + 1] - chain.centers[i]).normalized();
    directions.push_back(d);
  }
  for (const Layout* l : {&circle, &chain}) {
    std::vector<GlobalPositioningResult> runs;
    for (int threads : {1, 2, 3}) {
      GlobalPositioningOptions options;
      options.threads = threads;
      runs.push_back(PositionCamerasAndPoints(
          l->centers.size(), l->points.size(), l->observations, options,
          l == &chain ? directions : std::vector<CameraDirection>{}));
      ASSERT_TRUE(runs.back().usable) << runs.back().message;
    }
    EXPECT_LT(ErrorOverExtent(*l, runs[0]), 0.01);
    for (size_t t = 1; t < runs.size(); ++t) {
      EXPECT_EQ(runs[t].iterations, runs[0].iterations);
      EXPECT_EQ(runs[t].final_cost, runs[0].final_cost);
      for (size_t i = 0; i < l->centers.size(); ++i) {
        ASSERT_EQ(runs[t].centers[i], runs[0].centers[i]) << "camera " << i;
      }
      for (size_t p = 0; p < l->points.size(); ++p) {
        ASSERT_EQ(runs[t].points[p], runs[0].points[p]) << "point " << p;
      }
    }
  }
}

}  // namespace
}  // namespace vantage
