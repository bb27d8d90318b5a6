#include "io/images/image_reader.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <opencv2/imgcodecs.hpp>
#include <random>
#include <string>
#include <vector>

#include "pipeline/base/error.h"
#include "tests/support/temp_dir_test.h"

namespace vantage {
namespace {

namespace fs = std::filesystem;

const std::string kDatasets = VANTAGE_SHARED_DATASETS;
const std::string kFountain0 =
    kDatasets + "/strecha/fountain-P11/images/0000.jpg";
const std::string kSceaux0 = kDatasets + "/sceaux-castle/images/100_7100.JPG";

// A smooth, non-constant test pattern of the given depth and channels.
cv::Mat Pattern(int depth, int channels, int width = 97, int height = 61) {
  cv::Mat image(height, width, CV_MAKETYPE(depth, channels));
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      for (int c = 0; c < channels; ++c) {
        const int v8 = x + y + 30 * c;  // < 256 for the sizes used
        if (depth == CV_8U) {
          image.ptr<uint8_t>(y)[x * channels + c] = static_cast<uint8_t>(v8);
        } else {  // spread over 16 bits, not a multiple of 257
          image.ptr<uint16_t>(y)[x * channels + c] =
              static_cast<uint16_t>(v8 * 257 + (x % 7) * 11);
        }
      }
    }
  }
  return image;
}

// What ReadImage should give for `written`: 16-bit scaled by 255/65535.
cv::Mat ExpectedEightBit(const cv::Mat& written) {
  cv::Mat expected;
  written.convertTo(expected, CV_8U,
                    written.depth() == CV_16U ? 255.0 / 65535.0 : 1.0);
  return expected;
}

// Expects ReadImage(path) to throw InputError naming the file and `reason`.
void ExpectRejected(const std::string& path, const std::string& reason) {
  try {
    ReadImage(path, nullptr);
    ADD_FAILURE() << path << " was accepted";
  } catch (const InputError& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find(fs::path(path).filename().string()),
              std::string::npos)
        << message;
    EXPECT_NE(message.find(reason), std::string::npos) << message;
    EXPECT_EQ(message.find('\n'), std::string::npos) << message;
  }
}

class ImageReaderTest : public TempDirTest {
 protected:
  std::string Path(const std::string& name) const {
    return (dir_ / name).string();
  }
};

struct RoundTripCase {
  const char* suffix;
  int depth;
  int channels;
  bool lossless;
};

TEST_F(ImageReaderTest, ReadsEveryFormatDepthAndChannelCount) {
  const RoundTripCase cases[] = {
      {".jpg", CV_8U, 1, false},  {".jpg", CV_8U, 3, false},
      {".png", CV_8U, 1, true},   {".png", CV_8U, 3, true},
      {".png", CV_16U, 1, true},  {".png", CV_16U, 3, true},
      {".tif", CV_8U, 1, true},   {".tif", CV_8U, 3, true},
      {".tiff", CV_16U, 1, true}, {".TIF", CV_16U, 3, true},
  };
  for (const RoundTripCase& c : cases) {
    const std::string name = "img_" + std::to_string(c.depth) + "_" +
                             std::to_string(c.channels) + c.suffix;
    SCOPED_TRACE(name);
    const cv::Mat written = Pattern(c.depth, c.channels);
    ASSERT_TRUE(cv::imwrite(Path(name), written));
    ImageInfo info;
    const cv::Mat image = ReadImage(Path(name), &info);
    EXPECT_EQ(info.path, Path(name));
    EXPECT_EQ(info.name, name);
    EXPECT_EQ(info.width, written.cols);
    EXPECT_EQ(info.height, written.rows);
    EXPECT_EQ(info.channels, c.channels);
    EXPECT_EQ(info.bit_depth, c.depth == CV_16U ? 16 : 8);
    ASSERT_EQ(image.type(), CV_MAKETYPE(CV_8U, c.channels));
    ASSERT_EQ(image.size(), written.size());
    const double max_error =
        cv::norm(image, ExpectedEightBit(written), cv::NORM_INF);
    if (c.lossless) {
      EXPECT_EQ(max_error, 0);
    } else {  // JPEG: close on a smooth pattern
      EXPECT_LT(cv::norm(image, ExpectedEightBit(written), cv::NORM_L1) /
                    written.total() / c.channels,
                3.0);
    }
  }
}

TEST_F(ImageReaderTest, ScalesSixteenBitToEightBit) {
  cv::Mat written(1, 4, CV_16UC1);
  written.at<uint16_t>(0, 0) = 0;
  written.at<uint16_t>(0, 1) = 128 * 257;
  written.at<uint16_t>(0, 2) = 128 * 257 + 129;  // 128.5: rounds up
  written.at<uint16_t>(0, 3) = 65535;
  ASSERT_TRUE(cv::imwrite(Path("ramp.png"), written));
  const cv::Mat image = ReadImage(Path("ramp.png"), nullptr);
  ASSERT_EQ(image.type(), CV_8UC1);
  EXPECT_EQ(image.at<uint8_t>(0, 0), 0);
  EXPECT_EQ(image.at<uint8_t>(0, 1), 128);
  EXPECT_EQ(image.at<uint8_t>(0, 2), 129);
  EXPECT_EQ(image.at<uint8_t>(0, 3), 255);
}

TEST_F(ImageReaderTest, DropsAlpha) {
  for (int depth : {CV_8U, CV_16U}) {
    const cv::Mat written = Pattern(depth, 4);
    ASSERT_TRUE(cv::imwrite(Path("alpha.png"), written));
    ImageInfo info;
    const cv::Mat image = ReadImage(Path("alpha.png"), &info);
    EXPECT_EQ(info.channels, 3);
    ASSERT_EQ(image.type(), CV_8UC3);
    cv::Mat bgr;
    cv::extractChannel(written, bgr, 0);  // compare the first channel
    cv::Mat first;
    cv::extractChannel(image, first, 0);
    EXPECT_EQ(cv::norm(first, ExpectedEightBit(bgr), cv::NORM_INF), 0);
  }
}

TEST_F(ImageReaderTest, RejectsEmptyAndNonImageFiles) {
  WriteText(Path("empty.jpg"), "");
  ExpectRejected(Path("empty.jpg"), "empty file (0 bytes)");
  WriteText(Path("notes.png"), "these are notes, not a picture\n");
  ExpectRejected(Path("notes.png"), "not an image (unrecognised format)");
  ExpectRejected(Path("missing.jpg"), "cannot open");
  fs::create_directory(Path("folder.jpg"));
  ExpectRejected(Path("folder.jpg"), "is a folder");
}

TEST_F(ImageReaderTest, RejectsTruncatedAndCorruptPng) {
  cv::Mat noise(200, 300, CV_8UC3);
  cv::randu(noise, 0, 256);  // incompressible: IDAT spans most of the file
  ASSERT_TRUE(cv::imwrite(Path("good.png"), noise));
  const std::string png = ReadText(Path("good.png"));
  ASSERT_NO_THROW(ReadImage(Path("good.png"), nullptr));

  WriteText(Path("half.png"), png.substr(0, png.size() / 2));
  ExpectRejected(Path("half.png"), "truncated PNG");
  // Everything but IEND: the decoder would have all pixels, still truncated.
  WriteText(Path("no_iend.png"), png.substr(0, png.size() - 12));
  ExpectRejected(Path("no_iend.png"), "truncated PNG");

  std::string flipped = png;
  flipped[flipped.size() / 2] ^= 0x5A;
  WriteText(Path("flipped.png"), flipped);
  ExpectRejected(Path("flipped.png"), "CRC mismatch in chunk 'IDAT'");
}

// Truncates and damages the JPEG at `source`, as a full disk or a bad copy
// would, and expects each to be rejected with the reason.
void ExpectDamagedJpegsRejected(const std::string& source,
                                const fs::path& dir) {
  const std::string jpeg = ReadText(source);
  ASSERT_GT(jpeg.size(), 20000u);
  const std::string half = (dir / "half.jpg").string();
  WriteText(half, jpeg.substr(0, jpeg.size() / 2));
  ExpectRejected(half, "truncated JPEG");

  // Garbage in the middle of the entropy-coded data.
  std::string garbled = jpeg;
  std::mt19937 random(7);
  for (size_t i = jpeg.size() / 2; i < jpeg.size() / 2 + 4096; ++i) {
    garbled[i] = static_cast<char>(random() & 0xFF);
  }
  const std::string corrupt = (dir / "garbled.jpg").string();
  WriteText(corrupt, garbled);
  ExpectRejected(corrupt, "corrupt JPEG data");

  // A missing header (the start of the file cut away): not a JPEG at all.
  const std::string headless = (dir / "headless.jpg").string();
  WriteText(headless, jpeg.substr(jpeg.size() / 3));
  ExpectRejected(headless, "not an image");
}

TEST_F(ImageReaderTest, RejectsTruncatedAndCorruptRealJpeg) {
  if (!fs::exists(kFountain0)) {
    GTEST_SKIP() << "real data absent: " << kFountain0;
  }
  ASSERT_NO_THROW(ReadImage(kFountain0, nullptr));
  ExpectDamagedJpegsRejected(kFountain0, dir_);
}

TEST_F(ImageReaderTest, RejectsTruncatedAndCorruptWrittenJpeg) {
  cv::Mat noise(400, 600, CV_8UC3);
  cv::randu(noise, 0, 256);
  ASSERT_TRUE(cv::imwrite(Path("noise.jpg"), noise));
  ExpectDamagedJpegsRejected(Path("noise.jpg"), dir_);
}

// Sets the frame size in the SOF0/SOF1/SOF2 header of `jpeg`, found by
// walking the marker segments from the start.
void SetJpegFrameSize(std::string* jpeg, int width, int height) {
  size_t pos = 2;  // after SOI
  while (pos + 9 < jpeg->size()) {
    const auto byte = [&](size_t i) {
      return static_cast<uint8_t>((*jpeg)[i]);
    };
    ASSERT_EQ(byte(pos), 0xFF) << "no marker at " << pos;
    const uint8_t marker = byte(pos + 1);
    if (marker >= 0xC0 && marker <= 0xC2) {
      (*jpeg)[pos + 5] = static_cast<char>(height >> 8);
      (*jpeg)[pos + 6] = static_cast<char>(height & 0xFF);
      (*jpeg)[pos + 7] = static_cast<char>(width >> 8);
      (*jpeg)[pos + 8] = static_cast<char>(width & 0xFF);
      return;
    }
    pos += 2 + (byte(pos + 2) << 8 | byte(pos + 3));
  }
  FAIL() << "no frame header";
}

// Found by fuzzing: a 199-byte progressive JPEG declaring 65,496 x 65,292
// pixels made the check's libjpeg reserve its coefficients (25 GB) and
// take seconds. A header declaring more pixels than OpenCV's decoder takes
// is now refused from the header (the limit is OpenCV's own,
// OPENCV_IO_MAX_IMAGE_PIXELS, so lowering it lowers ours), and so is a
// file too short for the pixels it declares.
TEST_F(ImageReaderTest, RejectsAJpegDeclaringMorePixelsThanTheDecoderTakes) {
  ASSERT_TRUE(cv::imwrite(Path("small.jpg"), Pattern(CV_8U, 3),
                          {cv::IMWRITE_JPEG_PROGRESSIVE, 1}));
  std::string jpeg = ReadText(Path("small.jpg"));
  SetJpegFrameSize(&jpeg, 65000, 65000);
  WriteText(Path("huge.jpg"), jpeg);
  ExpectRejected(Path("huge.jpg"), "image too large (65000 x 65000 pixels");
  // Within the limit, the same small file declaring 32,768 x 32,768
  // pixels is refused from its size: every 8x8 block takes a bit.
  SetJpegFrameSize(&jpeg, 32768, 32768);
  WriteText(Path("short.jpg"), jpeg);
  ExpectRejected(Path("short.jpg"), "cannot hold the 32768 x 32768 pixels");

  const char* before = std::getenv("OPENCV_IO_MAX_IMAGE_PIXELS");
  const std::string saved = before ? before : "";
  setenv("OPENCV_IO_MAX_IMAGE_PIXELS", "1000", 1);
  ExpectRejected(Path("small.jpg"), "image too large (97 x 61 pixels");
  if (before) {
    setenv("OPENCV_IO_MAX_IMAGE_PIXELS", saved.c_str(), 1);
  } else {
    unsetenv("OPENCV_IO_MAX_IMAGE_PIXELS");
  }
  EXPECT_NO_THROW(ReadImage(Path("small.jpg"), nullptr));
}

TEST_F(ImageReaderTest, RejectsTruncatedTiff) {
  cv::Mat noise(200, 300, CV_8UC3);
  cv::randu(noise, 0, 256);
  ASSERT_TRUE(cv::imwrite(Path("good.tif"), noise));
  const std::string tiff = ReadText(Path("good.tif"));
  WriteText(Path("half.tif"), tiff.substr(0, tiff.size() / 2));
  ExpectRejected(Path("half.tif"), "corrupt or unsupported image data");
}

TEST_F(ImageReaderTest, ListsImageFilesSortedAndFiltered) {
  for (const char* name : {"b.JPG", "a.png", "c.tiff", "e.jpeg", "d.txt",
                           "K.txt", "f.TIF", "noext", "g.jpg.bak"}) {
    WriteText(Path(name), "x");
  }
  fs::create_directory(Path("sub.jpg"));      // a folder, however named:
  WriteText(Path("sub.jpg/inner.jpg"), "x");  // its images are listed
  fs::create_directories(Path("shoot/day2"));
  WriteText(Path("shoot/day2/z.jpg"), "x");
  // Hidden folders and what Vantage wrote are not photos of the scene.
  fs::create_directory(Path(".thumbnails"));
  WriteText(Path(".thumbnails/t.jpg"), "x");
  fs::create_directories(Path("out/sparse"));
  WriteText(Path("out/report.json"), "{}");
  WriteText(Path("out/preview.png"), "x");
  fs::create_directory(Path("out.workspace"));
  WriteText(Path("out.workspace/database.db"), "x");
  WriteText(Path("out.workspace/thumb.png"), "x");
  const std::vector<std::string> expected = {Path("a.png"),
                                             Path("b.JPG"),
                                             Path("c.tiff"),
                                             Path("e.jpeg"),
                                             Path("f.TIF"),
                                             Path("shoot/day2/z.jpg"),
                                             Path("sub.jpg/inner.jpg")};
  EXPECT_EQ(ListImageFiles(dir_.string()), expected);
  EXPECT_EQ(ImageNameInFolder(dir_.string(), Path("shoot/day2/z.jpg")),
            "shoot/day2/z.jpg");
  EXPECT_EQ(ImageNameInFolder(dir_.string(), "/elsewhere/q.jpg"), "q.jpg");

  EXPECT_THROW(ListImageFiles(Path("missing")), InputError);
  try {
    ListImageFiles(Path("a.png"));
    ADD_FAILURE() << "a file was listed as a folder";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("a.png: not a folder"),
              std::string::npos)
        << e.what();
  }
}

TEST_F(ImageReaderTest, ReadsExifOfRealKodakPhoto) {
  if (!fs::exists(kSceaux0)) GTEST_SKIP() << "real data absent: " << kSceaux0;
  const ExifInfo exif = ReadExif(kSceaux0);
  EXPECT_TRUE(exif.present);
  EXPECT_EQ(exif.make, "EASTMAN KODAK COMPANY");
  EXPECT_EQ(exif.model, "KODAK Z612 ZOOM DIGITAL CAMERA");
  // The file stores 585/100 and a 35 mm equivalent of 35 (the Z612's
  // widest zoom setting), though the datasets README rounds to 5.8 mm.
  EXPECT_NEAR(exif.focal_length_mm, 5.85, 1e-6);
  EXPECT_EQ(exif.focal_length_35mm, 35);
  EXPECT_EQ(exif.orientation, 1);

  ImageInfo info;
  const cv::Mat image = ReadImage(kSceaux0, &info);
  EXPECT_EQ(info.width, 2832);
  EXPECT_EQ(info.height, 2128);
  EXPECT_EQ(info.channels, 3);
  EXPECT_EQ(image.cols, 2832);
  EXPECT_EQ(info.exif.make, exif.make);
  EXPECT_EQ(info.exif.model, exif.model);
  EXPECT_EQ(info.exif.focal_length_mm, exif.focal_length_mm);
}

// An APP1 EXIF segment written byte by byte (an independent writer, so
// exiv2 is tested against the format, not against itself): IFD0 with Make
// "TestMake  " (trailing blanks, as cameras pad) and Orientation 6.
std::string ExifSegment() {
  std::string tiff = std::string("II*\0", 4) + std::string("\x08\0\0\0", 4);
  auto u16 = [&tiff](int v) {
    tiff += static_cast<char>(v & 0xFF);
    tiff += static_cast<char>(v >> 8);
  };
  auto u32 = [&](int v) {
    u16(v & 0xFFFF);
    u16(v >> 16);
  };
  const std::string make("TestMake  \0", 11);
  u16(2);  // entries
  // Make: ASCII, its text after the 30-byte IFD.
  u16(0x010F);
  u16(2);
  u32(static_cast<int>(make.size()));
  u32(8 + 30);
  // Orientation: one SHORT, stored in the entry.
  u16(0x0112);
  u16(3);
  u32(1);
  u16(6);
  u16(0);
  u32(0);  // no next IFD
  tiff += make;
  const std::string body = std::string("Exif\0\0", 6) + tiff;
  const size_t length = body.size() + 2;
  return std::string("\xFF\xE1", 2) + static_cast<char>(length >> 8) +
         static_cast<char>(length & 0xFF) + body;
}

TEST_F(ImageReaderTest, RecordsButNeverAppliesExifOrientation) {
  const cv::Mat written = Pattern(CV_8U, 3, 120, 40);  // landscape
  ASSERT_TRUE(cv::imwrite(Path("plain.jpg"), written));
  std::string jpeg = ReadText(Path("plain.jpg"));
  jpeg.insert(2, ExifSegment());  // right after SOI
  WriteText(Path("rotated.jpg"), jpeg);

  ImageInfo info;
  const cv::Mat image = ReadImage(Path("rotated.jpg"), &info);
  EXPECT_EQ(image.cols, 120);  // as stored, not turned to portrait
  EXPECT_EQ(image.rows, 40);
  EXPECT_TRUE(info.exif.present);
  EXPECT_EQ(info.exif.orientation, 6);
  EXPECT_EQ(info.exif.make, "TestMake");
  EXPECT_EQ(info.exif.focal_length_mm, 0);
  EXPECT_EQ(ReadExif(Path("rotated.jpg")).orientation, 6);
  EXPECT_FALSE(ReadExif(Path("plain.jpg")).present);
}

TEST_F(ImageReaderTest, ReadExifNeverThrows) {
  WriteText(Path("empty.jpg"), "");
  WriteText(Path("notes.png"), "not a picture");
  for (const std::string& path :
       {Path("empty.jpg"), Path("notes.png"), Path("missing.jpg")}) {
    ExifInfo exif;
    EXPECT_NO_THROW(exif = ReadExif(path)) << path;
    EXPECT_FALSE(exif.present) << path;
    EXPECT_TRUE(exif.make.empty()) << path;
  }
}

}  // namespace
}  // namespace vantage
