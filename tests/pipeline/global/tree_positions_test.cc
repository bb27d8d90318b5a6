// The spanning-tree start: centres chained along the heaviest pairs.
#include "pipeline/global/tree_positions.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

namespace vantage {
namespace {

// The pair (i, j) of cameras with world-to-camera rotations r and centres
// c: x_j = R x_i + t with t = R_j (c_i - c_j), as verification gives it
// (unit length).
RelativeRotation Pair(ImageId i, ImageId j, const Eigen::Matrix3d& ri,
                      const Eigen::Matrix3d& rj, const Eigen::Vector3d& ci,
                      const Eigen::Vector3d& cj, double weight) {
  RelativeRotation p;
  p.image1 = i;
  p.image2 = j;
  p.rotation = rj * ri.transpose();
  p.translation = (rj * (ci - cj)).normalized();
  p.weight = weight;
  return p;
}

TEST(SpanningTreeCenters, ChainsAStreetFromItsHeaviestPairs) {
  std::map<ImageId, Eigen::Matrix3d> rotations;
  std::map<ImageId, Eigen::Vector3d> truth;
  for (ImageId i = 1; i <= 10; ++i) {
    rotations[i] =
        Eigen::AngleAxisd(0.1 * i, Eigen::Vector3d::UnitY()).toRotationMatrix();
    truth[i] = Eigen::Vector3d(2.0 * i, 0.1 * i * i, 0);  // a gentle bend
  }
  std::vector<RelativeRotation> pairs;
  for (ImageId i = 1; i < 10; ++i) {
    pairs.push_back(Pair(i, i + 1, rotations[i], rotations[i + 1], truth[i],
                         truth[i + 1], 100));
    if (i + 2 <= 10) {  // lighter, longer pairs the tree must not take
      RelativeRotation wrong = Pair(i, i + 2, rotations[i], rotations[i + 2],
                                    truth[i], truth[i + 2], 10);
      wrong.translation = -wrong.translation;
      pairs.push_back(wrong);
    }
  }
  // An image reached only by a pair without a translation stays out.
  rotations[11] = Eigen::Matrix3d::Identity();
  RelativeRotation no_translation;
  no_translation.image1 = 10;
  no_translation.image2 = 11;
  no_translation.weight = 1000;
  pairs.push_back(no_translation);

  const std::map<ImageId, Eigen::Vector3d> centers =
      SpanningTreeCenters(pairs, rotations);
  ASSERT_EQ(centers.size(), 10u);
  EXPECT_FALSE(centers.count(11));
  // Each step of the chain has unit length along the true direction.
  for (ImageId i = 1; i < 10; ++i) {
    const Eigen::Vector3d step = centers.at(i + 1) - centers.at(i);
    EXPECT_NEAR(step.norm(), 1.0, 1e-9);
    EXPECT_NEAR(step.dot((truth[i + 1] - truth[i]).normalized()), 1.0, 1e-9);
  }
}

TEST(SpanningTreeCenters, IsEmptyWithoutTranslations) {
  std::map<ImageId, Eigen::Matrix3d> rotations = {
      {1, Eigen::Matrix3d::Identity()}, {2, Eigen::Matrix3d::Identity()}};
  RelativeRotation p;
  p.image1 = 1;
  p.image2 = 2;
  EXPECT_TRUE(SpanningTreeCenters({p}, rotations).empty());
}

}  // namespace
}  // namespace vantage
