// COLMAP's exported PLY of a model and our PLY of the same model read the
// same, by our reader and by assimp as an independent one. The model is
// tests/data/inspect/colmap_model (see the README there for how it was made).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <tuple>

#include "io/models/colmap_model.h"
#include "io/ply/ply_io.h"
#include "tests/support/assimp_cloud.h"
#include "tests/support/temp_dir_test.h"

namespace vantage {
namespace {

const std::string kData =
    std::string(VANTAGE_SOURCE_DIR) + "/tests/data/inspect";

using Row = std::tuple<float, float, float, int, int, int>;

// Points as sorted rows: COLMAP's writers and ours need not share an order.
std::vector<Row> Rows(const PointCloud& cloud) {
  std::vector<Row> rows;
  for (size_t i = 0; i < cloud.xyz.size(); ++i) {
    rows.emplace_back(cloud.xyz[i].x(), cloud.xyz[i].y(), cloud.xyz[i].z(),
                      cloud.rgb[i][0], cloud.rgb[i][1], cloud.rgb[i][2]);
  }
  std::sort(rows.begin(), rows.end());
  return rows;
}

class ColmapPlyTest : public TempDirTest {};

TEST_F(ColmapPlyTest, OursAndColmapsPlyOfTheSameModelAgree) {
  const Reconstruction model = ReadColmapText(kData + "/colmap_model");
  const PointCloud from_colmap = ReadPly(kData + "/colmap_points.ply");
  const std::string ours_path = (dir_ / "ours.ply").string();
  WritePly(CloudFromReconstruction(model), ours_path);
  const PointCloud ours = ReadPly(ours_path);

  ASSERT_EQ(model.points().size(), 560u);
  ASSERT_EQ(from_colmap.xyz.size(), model.points().size());
  ASSERT_EQ(ours.xyz.size(), from_colmap.xyz.size());
  ASSERT_EQ(from_colmap.rgb.size(), from_colmap.xyz.size());
  EXPECT_EQ(Rows(ours), Rows(from_colmap));
}

TEST_F(ColmapPlyTest, AssimpReadsColmapsPlyAsWeDo) {
  const std::string path = kData + "/colmap_points.ply";
  const PointCloud cloud = ReadPly(path);
  const PointCloud theirs = ReadPlyWithAssimp(path);
  ASSERT_EQ(theirs.xyz.size(), cloud.xyz.size());
  EXPECT_EQ(Rows(theirs), Rows(cloud));
}

}  // namespace
}  // namespace vantage
