// report.json's pair rotation agreement: the model's relative rotations
// against the pairs', over all pairs and over the loop-closing ones.
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "pipeline/sfm/reconstruction_report.h"

namespace vantage {
namespace {

// Ten images on a circle looking inwards, named in walking order; pairs of
// neighbours, the loop closed by the pair (1, 10).
struct Ring {
  Reconstruction rec;
  MapperInput input;
};

Ring MakeRing(double loop_error_deg) {
  Ring r;
  Camera camera;
  camera.camera_id = 1;
  camera.width = 100;
  camera.height = 100;
  camera.params = {100, 100, 50, 50};
  r.rec.AddCamera(camera);
  std::vector<Eigen::Matrix3d> rotations;
  for (ImageId id = 1; id <= 10; ++id) {
    const double a = 2 * M_PI * (id - 1) / 10;
    const Eigen::Matrix3d rotation =
        Eigen::AngleAxisd(a, Eigen::Vector3d::UnitY()).toRotationMatrix();
    rotations.push_back(rotation);
    Image image;
    image.image_id = id;
    image.name = "img" + std::to_string(100 + id) + ".jpg";
    image.camera_id = 1;
    image.pose =
        Pose::FromRotationTranslation(rotation, Eigen::Vector3d(0, 0, 5));
    r.rec.AddImage(image);
    MapperImage mi;
    mi.image_id = id;
    mi.name = image.name;
    mi.camera_id = 1;
    r.input.images.push_back(mi);
  }
  auto add_pair = [&](ImageId a, ImageId b, double error_deg) {
    MapperPair pair;
    pair.image_id1 = a;
    pair.image_id2 = b;
    pair.geometry.type = TwoViewGeometryType::kCalibrated;
    pair.geometry.has_relative_pose = true;
    pair.geometry.R =
        Eigen::AngleAxisd(error_deg * M_PI / 180, Eigen::Vector3d::UnitX()) *
        rotations[b - 1] * rotations[a - 1].transpose();
    r.input.pairs.push_back(pair);
  };
  for (ImageId id = 1; id < 10; ++id) add_pair(id, id + 1, 0.0);
  add_pair(1, 10, loop_error_deg);
  return r;
}

TEST(PairRotationAgreement, ALoopThatClosesAgreesEverywhere) {
  const Ring ring = MakeRing(0.0);
  const nlohmann::json j = PairRotationAgreement(ring.rec, ring.input);
  EXPECT_EQ(j["all_pairs"]["count"], 10);
  EXPECT_EQ(j["loop_pairs"]["count"], 1);
  EXPECT_LT(j["all_pairs"]["max_deg"].get<double>(), 1e-4);
}

TEST(PairRotationAgreement, ALoopThatDoesNotCloseShowsInTheLoopPairs) {
  const Ring ring = MakeRing(5.0);
  const nlohmann::json j = PairRotationAgreement(ring.rec, ring.input);
  EXPECT_NEAR(j["loop_pairs"]["max_deg"].get<double>(), 5.0, 1e-4);
  EXPECT_LT(j["all_pairs"]["median_deg"].get<double>(), 1e-4);
}

// A chained pair (track closure) 3 degrees off is summed apart: the
// matched pairs' figures, and the loop's, stay what they were.
TEST(PairRotationAgreement, ChainedPairsAreSummedApart) {
  Ring ring = MakeRing(0.0);
  MapperPair chained = ring.input.pairs[0];  // 1-2
  chained.image_id2 = 3;
  chained.geometry.R =
      Eigen::AngleAxisd(3 * M_PI / 180, Eigen::Vector3d::UnitX()) *
      ring.rec.images().at(3).pose.Rotation() *
      ring.rec.images().at(1).pose.Rotation().transpose();
  chained.geometry.risks = kRiskChained;
  ring.input.pairs.push_back(chained);
  const nlohmann::json j = PairRotationAgreement(ring.rec, ring.input);
  EXPECT_EQ(j["all_pairs"]["count"], 10);
  EXPECT_LT(j["all_pairs"]["max_deg"].get<double>(), 1e-4);
  EXPECT_EQ(j["chained_pairs"]["count"], 1);
  EXPECT_NEAR(j["chained_pairs"]["max_deg"].get<double>(), 3.0, 1e-4);
}

}  // namespace
}  // namespace vantage
