// ReadColmapText on broken models: each case changes one file of a valid
// model and expects one line "FILE:LINE: problem".
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "io/models/colmap_model.h"
#include "pipeline/base/error.h"
#include "tests/support/temp_dir_test.h"

namespace vantage {
namespace {

const char kCameras[] =
    "# Camera list with one line of data per camera:\n"
    "1 PINHOLE 640 480 500 500 320 240\n";
const char kImages[] =
    "# Image list with two lines of data per image:\n"
    "1 1 0 0 0 0 0 0 1 a.jpg\n"
    "10 20 5 30 40 -1\n"
    "2 1 0 0 0 1 0 0 1 b.jpg\n"
    "11 21 5\n";
const char kPoints[] =
    "# 3D point list with one line of data per point:\n"
    "5 0 0 10 1 2 3 0.5 1 0 2 0\n";

struct BrokenCase {
  const char* file;                // the file replaced
  std::string contents;            // its new contents
  int line;                        // where the problem is reported
  std::vector<std::string> words;  // expected in the message
};

class ColmapModelErrorsTest : public TempDirTest {
 protected:
  void WriteModel(const BrokenCase& c) {
    WriteText(dir_ / "cameras.txt", kCameras);
    WriteText(dir_ / "images.txt", kImages);
    WriteText(dir_ / "points3D.txt", kPoints);
    WriteText(dir_ / c.file, c.contents);
  }
};

TEST_F(ColmapModelErrorsTest, ValidBaseModelReads) {
  WriteModel({"cameras.txt", kCameras, 0, {}});
  const Reconstruction r = ReadColmapText(dir_.string());
  EXPECT_EQ(r.images().size(), 2u);
  EXPECT_EQ(r.points().size(), 1u);
  EXPECT_EQ(r.NumObservations(), 2u);
}

TEST_F(ColmapModelErrorsTest, EachProblemNamesFileAndLine) {
  const std::vector<BrokenCase> cases = {
      {"cameras.txt",
       "# c\n1 OPENCV 640 480 1 1 1 1 0 0 0 0\n",
       2,
       {"unsupported camera model 'OPENCV'"}},
      {"cameras.txt",
       "1 PINHOLE 640 480 500 500 320\n",
       1,
       {"PINHOLE needs 4 parameters, found 3"}},
      {"cameras.txt", "1 PINHOLE 640 0 500 500 320 240\n", 1, {"HEIGHT"}},
      {"cameras.txt",
       "1 PINHOLE 640 480 500 five 320 240\n",
       1,
       {"bad parameter 'five'"}},
      {"cameras.txt",
       std::string(kCameras) + "1 PINHOLE 1 1 1 1 1 1\n",
       3,
       {"duplicate CAMERA_ID 1"}},
      {"cameras.txt", "1 BAL 640 480 500 0 0\n", 1, {"'BAL'"}},
      {"images.txt",
       "1 1 0 0 0 0 0 0 9 a.jpg\n\n",
       1,
       {"CAMERA_ID 9 is not in cameras.txt"}},
      {"images.txt",
       "1 1 0 0 0 0 0 nan 1 a.jpg\n\n",
       1,
       {"bad translation component 'nan'"}},
      {"images.txt", "1 0 0 0 0 0 0 0 1 a.jpg\n\n", 1, {"zero quaternion"}},
      {"images.txt", "1 1 0 0 0 0 0 0 1\n\n", 1, {"missing NAME"}},
      {"images.txt",
       "# h\n1 1 0 0 0 0 0 0 1 a.jpg\n",
       2,
       {"no POINTS2D line", "truncated"}},
      {"images.txt",
       "1 1 0 0 0 0 0 0 1 a.jpg\n10 20 5 30 40\n",
       2,
       {"missing POINT3D_ID"}},
      {"images.txt",
       "1 1 0 0 0 0 0 0 1 a.jpg\n10 20 -2\n",
       2,
       {"bad POINT3D_ID of a 2D point '-2'"}},
      {"images.txt",
       "1 1 0 0 0 0 0 0 1 a.jpg\n10 20 5\n1 1 0 0 0 0 0 0 1 b.jpg\n\n",
       3,
       {"duplicate IMAGE_ID 1"}},
      // A 2D point linked to 3D point 5, whose track does not list it.
      {"images.txt",
       std::string(kImages) + "3 1 0 0 0 2 0 0 1 c.jpg\n0 0 5\n",
       7,
       {"2D point 0 refers to 3D point 5"}},
      {"points3D.txt",
       "5 0 0 10 1 2 300 0.5 1 0 2 0\n",
       1,
       {"bad colour '300'"}},
      {"points3D.txt",
       "5 0 0 10 1 2 3 0.5 1 0 2\n",
       1,
       {"missing POINT2D_IDX"}},
      {"points3D.txt",
       "5 0 0 10 1 2 3 0.5 1 0 7 0\n",
       1,
       {"image 7 is not in images.txt"}},
      {"points3D.txt",
       "5 0 0 10 1 2 3 0.5 1 0 2 4\n",
       1,
       {"image 2 has only 1 2D points"}},
      {"points3D.txt",
       "5 0 0 10 1 2 3 0.5 1 1 2 0\n",
       1,
       {"track element (1, 1)", "no 3D point (-1)"}},
      {"points3D.txt",
       "5 0 0 10 1 2 3 0.5 1 0 2 0 1 0\n",
       1,
       {"track element (1, 0) is listed twice"}},
      {"points3D.txt",
       std::string(kPoints) + "5 0 0 1 1 1 1 1\n",
       3,
       {"duplicate POINT3D_ID 5"}},
  };
  for (const BrokenCase& c : cases) {
    WriteModel(c);
    const std::string where =
        (dir_ / c.file).string() + ":" + std::to_string(c.line) + ": ";
    SCOPED_TRACE(c.contents);
    try {
      ReadColmapText(dir_.string());
      ADD_FAILURE() << "no error for " << c.file;
    } catch (const InputError& e) {
      const std::string message = e.what();
      EXPECT_EQ(message.rfind(where, 0), 0u) << message;
      EXPECT_EQ(message.find('\n'), std::string::npos) << message;
      for (const std::string& word : c.words) {
        EXPECT_NE(message.find(word), std::string::npos)
            << "'" << word << "' missing from: " << message;
      }
    }
  }
}

TEST_F(ColmapModelErrorsTest, MissingFileIsNamed) {
  WriteText(dir_ / "cameras.txt", kCameras);
  WriteText(dir_ / "images.txt", kImages);
  try {
    ReadColmapText(dir_.string());
    FAIL() << "no error without points3D.txt";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()),
              (dir_ / "points3D.txt").string() +
                  ": cannot open: No such file or directory");
  }
}

}  // namespace
}  // namespace vantage
