// Rotation averaging and the triangle check on synthetic view graphs with
// known rotations, clean and with wrong pairs.
#include "pipeline/global/rotation_averaging.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <random>

#include "pipeline/global/cycle_check.h"

namespace vantage {
namespace {

Eigen::Matrix3d RandomRotation(std::mt19937& rng, double max_angle_rad) {
  std::normal_distribution<double> normal(0, 1);
  std::uniform_real_distribution<double> uniform(0, max_angle_rad);
  Eigen::Vector3d axis(normal(rng), normal(rng), normal(rng));
  return Eigen::AngleAxisd(uniform(rng), axis.normalized()).toRotationMatrix();
}

struct SyntheticGraph {
  std::map<ImageId, Eigen::Matrix3d> truth;
  std::vector<RelativeRotation> edges;
  std::vector<bool> is_outlier;
};

// `n` cameras in a ring, each paired with its `k` next neighbours (a walk
// round an object); relative rotations with Gaussian noise of `noise_deg`,
// a share `outliers` of the pairs replaced by random rotations.
SyntheticGraph MakeGraph(int n, int k, double noise_deg, double outliers,
                         uint32_t seed) {
  std::mt19937 rng(seed);
  SyntheticGraph g;
  for (int i = 1; i <= n; ++i) g.truth[i] = RandomRotation(rng, M_PI);
  std::vector<std::pair<ImageId, ImageId>> pairs;
  for (int i = 1; i <= n; ++i) {
    for (int d = 1; d <= k; ++d) {
      const int j = (i - 1 + d) % n + 1;
      pairs.emplace_back(std::min(i, j), std::max(i, j));
    }
  }
  std::shuffle(pairs.begin(), pairs.end(), rng);
  const size_t wrong = static_cast<size_t>(outliers * pairs.size());
  for (size_t p = 0; p < pairs.size(); ++p) {
    RelativeRotation e;
    e.image1 = pairs[p].first;
    e.image2 = pairs[p].second;
    const bool outlier = p < wrong;
    e.rotation =
        outlier ? RandomRotation(rng, M_PI)
                : Eigen::Matrix3d(RandomRotation(rng, noise_deg * M_PI / 180) *
                                  g.truth[e.image2] *
                                  g.truth[e.image1].transpose());
    e.weight = 100;
    g.edges.push_back(e);
    g.is_outlier.push_back(outlier);
  }
  return g;
}

// Rotation errors after aligning the estimate to the truth at one camera
// (the gauge), in degrees, sorted.
std::vector<double> Errors(const SyntheticGraph& g,
                           const RotationAveragingResult& r) {
  const ImageId ref = r.anchor;
  const Eigen::Matrix3d align =
      r.rotations.at(ref).transpose() * g.truth.at(ref);
  std::vector<double> errors;
  for (const auto& [id, rotation] : r.rotations) {
    errors.push_back(
        RotationAngleDeg(rotation * align * g.truth.at(id).transpose()));
  }
  std::sort(errors.begin(), errors.end());
  return errors;
}

TEST(RotationAveraging, RecoversCleanRotationsToTheNoise) {
  const SyntheticGraph g = MakeGraph(60, 6, 0.1, 0.0, 3);
  const RotationAveragingResult r = AverageRotations(g.edges);
  ASSERT_EQ(r.rotations.size(), 60u);
  const std::vector<double> errors = Errors(g, r);
  // Averaging over six pairs per camera does better than one pair's noise.
  EXPECT_LT(errors[errors.size() / 2], 0.1);
  EXPECT_LT(errors.back(), 0.3);
}

TEST(RotationAveraging, IgnoresAThirdOfThePairsBeingWrong) {
  // The spanning tree alone goes wrong here (a third of its edges are
  // random); the L1 and Geman-McClure steps must undo it.
  const SyntheticGraph g = MakeGraph(80, 8, 0.1, 0.33, 4);
  const RotationAveragingResult r = AverageRotations(g.edges);
  ASSERT_EQ(r.rotations.size(), 80u);
  const std::vector<double> errors = Errors(g, r);
  EXPECT_LT(errors[errors.size() / 2], 0.1);
  EXPECT_LT(errors.back(), 0.5);
  // The wrong pairs stand out by their residual.
  for (size_t e = 0; e < g.edges.size(); ++e) {
    if (!g.is_outlier[e]) {
      EXPECT_LT(r.residual_deg[e], 1.0) << e;
    }
  }
}

// The breakdown point: the largest share of wrong pairs (in steps of 5%)
// at which every camera is still within a degree, on the ring with 8
// neighbours per camera (16 pairs each). A camera can be recovered only
// while most of its own pairs are right: at 40% wrong pairs one camera in
// seven has half or more of its 16 wrong (binomial), so about 35-40% is
// the most any method can take here. Measured: 35%.
TEST(RotationAveraging, BreakdownPointIsAtLeastThirtyFivePercentWrongPairs) {
  double breakdown = 0;
  for (int percent = 5; percent <= 80; percent += 5) {
    bool all_seeds = true;
    for (uint32_t seed : {11u, 12u, 13u}) {
      const SyntheticGraph g = MakeGraph(80, 8, 0.1, percent / 100.0, seed);
      const RotationAveragingResult r = AverageRotations(g.edges);
      all_seeds =
          all_seeds && r.rotations.size() == 80u && Errors(g, r).back() < 1.0;
    }
    if (!all_seeds) break;
    breakdown = percent;
  }
  std::cout << "rotation averaging holds up to " << breakdown
            << "% wrong pairs (ring of 80, 8 neighbours, 3 seeds)\n";
  EXPECT_GE(breakdown, 35);
}

TEST(RotationAveraging, EstimatesOnlyTheAnchorsComponent) {
  SyntheticGraph a = MakeGraph(10, 3, 0.1, 0.0, 5);
  // A second ring, images 101..105, not linked to the first.
  SyntheticGraph b = MakeGraph(5, 2, 0.1, 0.0, 6);
  for (RelativeRotation e : b.edges) {
    e.image1 += 100;
    e.image2 += 100;
    e.weight = 1;  // weaker: the anchor is in the first ring
    a.edges.push_back(e);
  }
  const RotationAveragingResult r = AverageRotations(a.edges);
  EXPECT_EQ(r.rotations.size(), 10u);
  EXPECT_LT(r.residual_deg.back(), 0);  // the second ring's edges: unset
}

TEST(CycleCheck, RemovesWrongPairsAndKeepsTheRest) {
  const SyntheticGraph g = MakeGraph(40, 4, 0.1, 0.1, 7);
  const CycleCheckResult check =
      CheckTriangles(g.edges, std::vector<double>(g.edges.size(), 1.0));
  size_t wrong_kept = 0, right_removed = 0;
  for (size_t e = 0; e < g.edges.size(); ++e) {
    if (g.is_outlier[e] && check.consistent[e]) ++wrong_kept;
    if (!g.is_outlier[e] && !check.consistent[e]) ++right_removed;
  }
  EXPECT_EQ(wrong_kept, 0u);
  // A right pair loses only if every one of its triangles holds a wrong
  // pair: rare with 4 neighbours per camera.
  EXPECT_LE(right_removed, g.edges.size() / 20);
  EXPECT_GT(check.triangles, g.edges.size());
}

TEST(CycleCheck, KeepsPairsInNoTriangleAndDropsDuplicates) {
  std::vector<RelativeRotation> edges(3);
  edges[0].image1 = 1;
  edges[0].image2 = 2;
  edges[1].image1 = 2;
  edges[1].image2 = 3;
  edges[2] = edges[0];  // the same pair again
  const CycleCheckResult check = CheckTriangles(edges, {1.0, 1.0, 1.0});
  EXPECT_TRUE(check.consistent[0]);
  EXPECT_TRUE(check.consistent[1]);
  EXPECT_FALSE(check.consistent[2]);
  EXPECT_EQ(check.triangles, 0u);
}

}  // namespace
}  // namespace vantage
