// OpenDroneMap's gcp_list.txt as found in the wild: a byte-order mark,
// CRLF line ends, comments, unnamed points grouped by their coordinates,
// extra columns; and the one-line errors.
#include "pipeline/georeference/gcp_list.h"

#include <gtest/gtest.h>

#include <fstream>

#include "pipeline/base/error.h"
#include "tests/support/temp_dir.h"

namespace vantage {
namespace {

std::string Write(const testing::ScopedTempDir& dir, const std::string& text) {
  const std::string path = dir.Sub("gcp_list.txt");
  std::ofstream(path, std::ios::binary) << text;
  return path;
}

TEST(GcpList, ReadsNamedAndUnnamedPointsWithTheirMarks) {
  testing::ScopedTempDir dir("gcp_list");
  const GcpList list = ReadGcpList(
      Write(dir,
            "\xEF\xBB\xBF+proj=utm +zone=33 +datum=WGS84 +units=m +no_defs\r\n"
            "# surveyed 2026-05-01\r\n"
            "386557.12 6173999.50 36.20 1021.5 766.25 01.jpg gcp1 extra\r\n"
            "386557.12 6173999.50 36.20 900 700 02.jpg gcp1\r\n"
            "\r\n"
            "386600.00 6174010.00 35.00 10 20 01.jpg\r\n"
            "386600.00 6174010.00 35.00 30 40 03.jpg\r\n"));
  EXPECT_EQ(list.crs, "+proj=utm +zone=33 +datum=WGS84 +units=m +no_defs");
  ASSERT_EQ(list.points.size(), 2u);
  EXPECT_EQ(list.points[0].name, "gcp1");
  ASSERT_EQ(list.points[0].observations.size(), 2u);
  EXPECT_EQ(list.points[0].observations[0].image_name, "01.jpg");
  EXPECT_EQ(list.points[0].observations[0].pixel,
            Eigen::Vector2d(1021.5, 766.25));
  EXPECT_EQ(list.points[0].geo, Eigen::Vector3d(386557.12, 6173999.50, 36.20));
  EXPECT_EQ(list.points[1].name, "gcp-2");  // unnamed: by coordinates
  EXPECT_EQ(list.points[1].observations.size(), 2u);
  EXPECT_EQ(list.points[1].observations[1].line, 7);
}

TEST(GcpList, ErrorsNameTheFileAndLine) {
  testing::ScopedTempDir dir("gcp_list");
  struct Case {
    std::string text, expected;
  };
  for (const Case& c : std::vector<Case>{
           {"", "the first line must name the coordinate reference system"},
           {"EPSG:32633\n1 2 3 4 5\n", ":2: expected geo_x geo_y geo_z"},
           {"EPSG:32633\n1 2 3 4 x a.jpg\n", ":2: pixel_y is not a number"},
           {"EPSG:32633\n1 2 3 4 5 a.jpg p\n9 2 3 4 5 b.jpg p\n",
            ":3: ground control point 'p' has other coordinates here than on "
            "line 2"}}) {
    const std::string path = Write(dir, c.text);
    try {
      ReadGcpList(path);
      ADD_FAILURE() << c.text;
    } catch (const InputError& e) {
      const std::string what = e.what();
      EXPECT_EQ(what.rfind(path, 0), 0u) << what;
      EXPECT_NE(what.find(c.expected), std::string::npos) << what;
    }
  }
  EXPECT_THROW(ReadGcpList(dir.Sub("missing.txt")), InputError);
}

}  // namespace
}  // namespace vantage
