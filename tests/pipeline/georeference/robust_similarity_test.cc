// The robust similarity on camera centres with GPS-like noise and wrong
// fixes, and its refusals: too few positions, positions on one line.
#include "pipeline/georeference/robust_similarity.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <random>

namespace vantage {
namespace {

Similarity3 KnownSimilarity() {
  Similarity3 s;
  s.scale = 7.5;
  s.rotation =
      Eigen::AngleAxisd(0.7, Eigen::Vector3d(0.2, -0.4, 1).normalized())
          .toRotationMatrix();
  s.translation = {120, -45, 8};
  return s;
}

TEST(RobustSimilarity, RecoversTheSimilarityDespiteWrongFixes) {
  // 30 cameras over a 200 x 120 m site, fixes with 2 m (horizontal) and
  // 3 m (vertical) noise, and four fixes 40-80 m off (multipath).
  std::mt19937 rng(5);
  std::normal_distribution<double> normal(0, 1);
  std::uniform_real_distribution<double> uniform(0, 1);
  const Similarity3 truth = KnownSimilarity();
  const Similarity3 to_model = truth.Inverse();
  std::vector<Eigen::Vector3d> model, measured;
  for (int i = 0; i < 30; ++i) {
    const Eigen::Vector3d enu(200 * uniform(rng), 120 * uniform(rng),
                              2 * uniform(rng));
    model.push_back(to_model.Apply(enu));
    Eigen::Vector3d fix =
        enu +
        Eigen::Vector3d(2 * normal(rng), 2 * normal(rng), 3 * normal(rng));
    if (i % 8 == 3) fix += Eigen::Vector3d(40 + 40 * uniform(rng), 30, 0);
    measured.push_back(fix);
  }
  const RobustSimilarity fit = FitRobustSimilarity(model, measured, {});
  ASSERT_TRUE(fit.found) << fit.why;
  for (int i = 0; i < 30; ++i) {
    EXPECT_EQ(fit.inlier[i], i % 8 != 3) << i;
  }
  EXPECT_EQ(fit.inliers, 26);
  // 26 fixes of ~4.1 m 3D noise: the fit's RMS is about that noise.
  EXPECT_GT(fit.rms_m, 3);
  EXPECT_LT(fit.rms_m, 5.5);
  EXPECT_NEAR(fit.model_to_measured.scale, truth.scale, 0.05 * truth.scale);
  // Every true position within a metre or two (noise / sqrt(26) at the
  // centre, a little more at the corners).
  for (int i = 0; i < 30; ++i) {
    EXPECT_LT(
        (fit.model_to_measured.Apply(model[i]) - truth.Apply(model[i])).norm(),
        3.0);
  }
}

TEST(RobustSimilarity, RefusesTooFewOrCollinearPositions) {
  const std::vector<Eigen::Vector3d> two = {{0, 0, 0}, {1, 0, 0}};
  EXPECT_FALSE(FitRobustSimilarity(two, two, {}).found);
  std::vector<Eigen::Vector3d> line;
  for (int i = 0; i < 10; ++i) line.emplace_back(10.0 * i, 0.5 * (i % 2), 0);
  const RobustSimilarity fit = FitRobustSimilarity(line, line, {});
  EXPECT_FALSE(fit.found);
  EXPECT_NE(fit.why.find("on one line"), std::string::npos) << fit.why;
}

}  // namespace
}  // namespace vantage
