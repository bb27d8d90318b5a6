// GPS position and capture time from EXIF: a segment written byte by byte
// (an independent writer, so exiv2 is tested against the format), and the
// real Lund phone photos.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <string>
#include <vector>

#include "io/images/image_reader.h"
#include "tests/support/temp_dir_test.h"

namespace vantage {
namespace {

namespace fs = std::filesystem;

// A little-endian TIFF of IFDs whose entries' out-of-line values follow
// each IFD.
class TiffWriter {
 public:
  struct Entry {
    int tag;
    int type;           // 1 BYTE, 2 ASCII, 4 LONG, 5 RATIONAL
    int count;          // values (characters with the NUL for ASCII)
    std::string bytes;  // the values as stored
  };
  static std::string Rationals(const std::vector<std::pair<int, int>>& v) {
    std::string out;
    for (const auto& [num, den] : v) out += U32(num) + U32(den);
    return out;
  }
  static std::string U32(uint32_t v) {
    return {static_cast<char>(v & 0xFF), static_cast<char>((v >> 8) & 0xFF),
            static_cast<char>((v >> 16) & 0xFF),
            static_cast<char>((v >> 24) & 0xFF)};
  }
  static std::string U16(int v) {
    return {static_cast<char>(v & 0xFF), static_cast<char>((v >> 8) & 0xFF)};
  }
  // The IFD's bytes at `offset` (its out-of-line data right after it).
  static std::string Ifd(const std::vector<Entry>& entries, uint32_t offset) {
    std::string head = U16(static_cast<int>(entries.size()));
    std::string data;
    const uint32_t data_start = offset + 2 + 12 * entries.size() + 4;
    for (const Entry& e : entries) {
      head += U16(e.tag) + U16(e.type) + U32(e.count);
      if (e.bytes.size() <= 4) {
        head += e.bytes + std::string(4 - e.bytes.size(), '\0');
      } else {
        head += U32(data_start + static_cast<uint32_t>(data.size()));
        data += e.bytes;
      }
    }
    return head + U32(0) + data;
  }
};

// IFD0 -> Exif IFD (DateTimeOriginal, SubSecTimeOriginal) and GPS IFD
// (33 51' 2.4" S, 151 12' 3.5" W, 58.5 m), as an APP1 segment.
std::string GpsExifSegment() {
  using W = TiffWriter;
  const uint32_t ifd0 = 8, exif_ifd = ifd0 + 30;
  const std::string date("2019:07:04 10:20:30\0", 20);
  const std::string exif =
      W::Ifd({{0x9003, 2, 20, date}, {0x9291, 2, 3, std::string("25\0", 3)}},
             exif_ifd);
  const uint32_t gps_ifd = exif_ifd + static_cast<uint32_t>(exif.size());
  const std::string gps =
      W::Ifd({{1, 2, 2, std::string("S\0", 2)},
              {2, 5, 3, W::Rationals({{33, 1}, {51, 1}, {24, 10}})},
              {3, 2, 2, std::string("W\0", 2)},
              {4, 5, 3, W::Rationals({{151, 1}, {12, 1}, {35, 10}})},
              {5, 1, 1, std::string("\0", 1)},
              {6, 5, 1, W::Rationals({{117, 2}})}},
             gps_ifd);
  const std::string tiff = std::string("II*\0", 4) + W::U32(ifd0) +
                           W::Ifd({{0x8769, 4, 1, W::U32(exif_ifd)},
                                   {0x8825, 4, 1, W::U32(gps_ifd)}},
                                  ifd0) +
                           exif + gps;
  const std::string body = std::string("Exif\0\0", 6) + tiff;
  const size_t length = body.size() + 2;
  return std::string("\xFF\xE1", 2) + static_cast<char>(length >> 8) +
         static_cast<char>(length & 0xFF) + body;
}

class ExifGpsTest : public TempDirTest {};

TEST_F(ExifGpsTest, ReadsPositionAltitudeAndCaptureTime) {
  const std::string plain = (dir_ / "plain.jpg").string();
  ASSERT_TRUE(cv::imwrite(plain, cv::Mat(16, 16, CV_8UC3, cv::Scalar(90))));
  std::ifstream in(plain, std::ios::binary);
  std::string jpeg((std::istreambuf_iterator<char>(in)), {});
  jpeg.insert(2, GpsExifSegment());  // right after SOI
  const std::string tagged = (dir_ / "tagged.jpg").string();
  std::ofstream(tagged, std::ios::binary) << jpeg;

  const ExifInfo exif = ReadExif(tagged);
  ASSERT_TRUE(exif.present);
  ASSERT_TRUE(exif.has_gps);
  EXPECT_NEAR(exif.gps_latitude_deg, -(33 + 51 / 60.0 + 2.4 / 3600), 1e-9);
  EXPECT_NEAR(exif.gps_longitude_deg, -(151 + 12 / 60.0 + 3.5 / 3600), 1e-9);
  ASSERT_TRUE(exif.has_gps_altitude);
  EXPECT_DOUBLE_EQ(exif.gps_altitude_m, 58.5);
  ASSERT_TRUE(exif.has_capture_time);
  EXPECT_DOUBLE_EQ(exif.capture_time_s,
                   1562235630.25);  // 2019-07-04 10:20:30.25

  const ExifInfo none = ReadExif(plain);
  EXPECT_FALSE(none.has_gps);
  EXPECT_FALSE(none.has_capture_time);
}

TEST_F(ExifGpsTest, LundPhonePhotosHaveGps) {
  const std::string lund =
      std::string(VANTAGE_SHARED_DATASETS) + "/lund/images/01.jpg";
  if (!fs::exists(lund)) GTEST_SKIP() << "real data absent: " << lund;
  const ExifInfo exif = ReadExif(lund);
  ASSERT_TRUE(exif.has_gps);
  // 55 41' 53.4" N, 13 11' 43.4" E, 37 m (the file's rationals).
  EXPECT_NEAR(exif.gps_latitude_deg, 55 + 41 / 60.0 + 53.4 / 3600, 1e-9);
  EXPECT_NEAR(exif.gps_longitude_deg, 13 + 11 / 60.0 + 43.4 / 3600, 1e-9);
  EXPECT_DOUBLE_EQ(exif.gps_altitude_m, 37);
}

}  // namespace
}  // namespace vantage
