// `vantage reconstruct --gcp / --georeference gps` refusing what cannot
// work before anything runs: one line naming the file and the problem,
// exit code 2, no output folder and no workspace.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "tests/support/vantage_cli.h"

namespace vantage {
namespace {

namespace fs = std::filesystem;
using testing::RunVantage;

const std::string kSample =
    std::string(VANTAGE_SOURCE_DIR) + "/datasets/sample/fountain-P11/images";

struct Refusal {
  testing::CommandRun run;
  bool wrote_anything;
};

Refusal Reconstruct(const testing::ScopedTempDir& dir,
                    const std::string& options) {
  const std::string out = dir.Sub("out");
  Refusal r;
  r.run = RunVantage("reconstruct " + kSample + " -o " + out + " " + options);
  r.wrote_anything = fs::exists(out) || fs::exists(out + ".workspace");
  return r;
}

std::string WriteFile(const testing::ScopedTempDir& dir,
                      const std::string& text) {
  const std::string path = dir.Sub("gcp_list.txt");
  std::ofstream(path) << text;
  return path;
}

// One line, naming `file`, saying `problem`.
void ExpectOneLineError(const Refusal& r, const std::string& file,
                        const std::string& problem) {
  EXPECT_EQ(r.run.exit_code, 2) << r.run.output;
  EXPECT_FALSE(r.wrote_anything);
  std::string text = r.run.output;
  while (!text.empty() && text.back() == '\n') text.pop_back();
  EXPECT_EQ(text.find('\n'), std::string::npos) << r.run.output;
  EXPECT_NE(text.find(file), std::string::npos) << r.run.output;
  EXPECT_NE(text.find(problem), std::string::npos) << r.run.output;
}

const char* kThreePoints =
    "1000.0 2000.0 30.0 100 200 0000.jpg a\n"
    "1000.0 2000.0 30.0 110 210 0001.jpg a\n"
    "1010.0 2000.0 30.0 300 200 0000.jpg b\n"
    "1010.0 2000.0 30.0 310 210 0001.jpg b\n"
    "1000.0 2010.0 31.0 100 400 0000.jpg c\n"
    "1000.0 2010.0 31.0 110 410 0001.jpg c\n";

TEST(GeoreferenceCli, UnknownCrsIsOneLineAndNothingWritten) {
  testing::ScopedTempDir dir("geo_cli");
  const std::string gcp =
      WriteFile(dir, std::string("EPSG:NOT_A_CODE\n") + kThreePoints);
  ExpectOneLineError(Reconstruct(dir, "--gcp " + gcp), gcp + ":1",
                     "unknown coordinate reference system 'EPSG:NOT_A_CODE'");
}

TEST(GeoreferenceCli, ImageNotInTheFolderIsOneLineAndNothingWritten) {
  testing::ScopedTempDir dir("geo_cli");
  const std::string gcp =
      WriteFile(dir, std::string("EPSG:32633\n") + kThreePoints +
                         "1000.0 2010.0 31.0 120 420 IMG_9999.JPG c\n");
  ExpectOneLineError(Reconstruct(dir, "--gcp " + gcp), gcp + ":8",
                     "image 'IMG_9999.JPG' is not in " + kSample);
}

TEST(GeoreferenceCli, FewerThanThreeUsablePointsIsOneLineAndNothingWritten) {
  testing::ScopedTempDir dir("geo_cli");
  // Three points, but one is a check point and one is marked only once.
  const std::string gcp = WriteFile(dir,
                                    "WGS84 UTM 33N\n"
                                    "1000.0 2000.0 30.0 100 200 0000.jpg a\n"
                                    "1000.0 2000.0 30.0 110 210 0001.jpg a\n"
                                    "1010.0 2000.0 30.0 300 200 0000.jpg b\n"
                                    "1000.0 2010.0 31.0 100 400 0000.jpg c\n"
                                    "1000.0 2010.0 31.0 110 410 0001.jpg c\n");
  ExpectOneLineError(Reconstruct(dir, "--gcp " + gcp + " --gcp-check c"), gcp,
                     "1 usable control point(s)");
}

TEST(GeoreferenceCli, MalformedLineAndUnknownCheckNameAreRefused) {
  testing::ScopedTempDir dir("geo_cli");
  const std::string gcp =
      WriteFile(dir, "EPSG:32633\n1000.0 2000.0 thirty 100 200 0000.jpg a\n");
  ExpectOneLineError(Reconstruct(dir, "--gcp " + gcp), gcp + ":2",
                     "geo_z is not a number");
  const std::string good =
      WriteFile(dir, std::string("EPSG:32633\n") + kThreePoints);
  ExpectOneLineError(Reconstruct(dir, "--gcp " + good + " --gcp-check zz"),
                     "--gcp-check", "'zz' is not a point of " + good);
}

TEST(GeoreferenceCli, GpsWithoutGpsInTheImagesIsOneLine) {
  // The embedded sample's images carry no EXIF GPS.
  testing::ScopedTempDir dir("geo_cli");
  ExpectOneLineError(Reconstruct(dir, "--georeference gps"), kSample,
                     "0 of 11 images carry an EXIF GPS position");
  ExpectOneLineError(Reconstruct(dir, "--georeference gps --crs EPSG:4326"),
                     kSample, "0 of 11");
}

TEST(GeoreferenceCli, CrsThatIsNotProjectedIsRefused) {
  testing::ScopedTempDir dir("geo_cli");
  const std::string gcp =
      WriteFile(dir, std::string("EPSG:32633\n") + kThreePoints);
  ExpectOneLineError(Reconstruct(dir, "--gcp " + gcp + " --crs EPSG:4326"),
                     "--crs", "is not a projected CRS");
}

}  // namespace
}  // namespace vantage
