#include "io/ply/ply_io.h"

#include <assimp/scene.h>
#include <gtest/gtest.h>
#include <unistd.h>
#include <assimp/Importer.hpp>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <type_traits>
#include <vector>

#include "pipeline/base/error.h"
#include "tests/support/assimp_cloud.h"
#include "tests/support/temp_dir_test.h"

namespace vantage {
namespace {

namespace fs = std::filesystem;

// A cloud whose colours take every byte value in each channel. The first x
// is 1.0000012f, whose first byte (little-endian) is '\n': assimp 5.2's
// reader drops such a byte after the header, a reader bug to stay clear of.
PointCloud ColouredCloud(int n = 300) {
  PointCloud cloud;
  for (int i = 0; i < n; ++i) {
    cloud.xyz.emplace_back(0.37f * i - 5.0f, 1e-3f * i, -1e6f + i);
    cloud.rgb.push_back({static_cast<uint8_t>(i), static_cast<uint8_t>(255 - i),
                         static_cast<uint8_t>(i * 7)});
  }
  cloud.xyz[0].x() = 1.0000011920928955f;
  return cloud;
}

void ExpectSameCloud(const PointCloud& a, const PointCloud& b) {
  ASSERT_EQ(a.xyz.size(), b.xyz.size());
  ASSERT_EQ(a.rgb.size(), b.rgb.size());
  for (size_t i = 0; i < a.xyz.size(); ++i) {
    EXPECT_EQ(a.xyz[i], b.xyz[i]) << "point " << i;  // floats, stored as is
  }
  for (size_t i = 0; i < a.rgb.size(); ++i) {
    EXPECT_EQ(a.rgb[i], b.rgb[i]) << "point " << i;
  }
}

std::vector<std::string> HeaderLines(const std::string& bytes) {
  const size_t end = bytes.find("end_header\n");
  EXPECT_NE(end, std::string::npos);
  std::vector<std::string> lines;
  std::istringstream in(bytes.substr(0, end));
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

class PlyIoTest : public TempDirTest {
 protected:
  std::string Path(const std::string& name) const {
    return (dir_ / name).string();
  }

  // ReadPly's message for a file holding `bytes`; checks that it names the
  // file, is one line and holds `words`.
  void ExpectError(const std::string& name, const std::string& bytes,
                   const std::vector<std::string>& words) {
    const std::string path = Path(name);
    WriteText(path, bytes);
    ExpectErrorForFile(path, words);
  }

  static void ExpectErrorForFile(const std::string& path,
                                 const std::vector<std::string>& words) {
    try {
      ReadPly(path);
      ADD_FAILURE() << "ReadPly(" << path << ") did not throw";
    } catch (const InputError& e) {
      const std::string message = e.what();
      EXPECT_EQ(message.rfind(path + ": ", 0), 0u) << message;
      EXPECT_EQ(message.find('\n'), std::string::npos) << message;
      for (const std::string& word : words) {
        EXPECT_NE(message.find(word), std::string::npos)
            << "'" << word << "' missing from: " << message;
      }
    }
  }
};

TEST_F(PlyIoTest, RoundTripKeepsCoordinatesAndColours) {
  const PointCloud cloud = ColouredCloud();
  const std::string path = Path("cloud.ply");
  WritePly(cloud, path);
  EXPECT_FALSE(fs::exists(path + ".tmp"));
  ExpectSameCloud(cloud, ReadPly(path));
}

TEST_F(PlyIoTest, RoundTripWithoutColours) {
  PointCloud cloud = ColouredCloud(10);
  cloud.rgb.clear();
  WritePly(cloud, Path("plain.ply"));
  const PointCloud read = ReadPly(Path("plain.ply"));
  EXPECT_TRUE(read.rgb.empty());
  ExpectSameCloud(cloud, read);
}

TEST_F(PlyIoTest, BinaryHeaderDeclaresFloatXyzAndUcharRgb) {
  const PointCloud cloud = ColouredCloud();
  const std::string path = Path("cloud.ply");
  WritePly(cloud, path);
  const std::string bytes = ReadText(path);
  const std::vector<std::string> lines = HeaderLines(bytes);
  const std::vector<std::string> expected = {"ply",
                                             "format binary_little_endian 1.0",
                                             "comment written by Vantage",
                                             "element vertex 300",
                                             "property float x",
                                             "property float y",
                                             "property float z",
                                             "property uchar red",
                                             "property uchar green",
                                             "property uchar blue"};
  EXPECT_EQ(lines, expected);
  // The body is exactly what the header declares: 3 floats and 3 bytes per
  // vertex (assimp 5.2's exporter writes 16 bytes of float colour instead).
  const size_t header_size = bytes.find("end_header\n") + 11;
  EXPECT_EQ(bytes.size(), header_size + 300 * 15);
}

TEST_F(PlyIoTest, AssimpReadsTheWrittenFile) {
  PointCloud cloud = ColouredCloud();
  cloud.xyz[0].x() = 0.5f;  // see ColouredCloud: a first byte assimp keeps
  const std::string path = Path("cloud.ply");
  WritePly(cloud, path);

  const PointCloud theirs = ReadPlyWithAssimp(path);
  ASSERT_EQ(theirs.xyz.size(), cloud.xyz.size());
  for (size_t i = 0; i < theirs.xyz.size(); ++i) {
    EXPECT_EQ(theirs.xyz[i], cloud.xyz[i]);
    EXPECT_EQ(theirs.rgb[i], cloud.rgb[i]);
  }
}

TEST_F(PlyIoTest, ReadsAsciiWithExtraPropertiesAndFaces) {
  const std::string path = Path("mesh.ply");
  WriteText(path,
            "ply\r\n"
            "format ascii 1.0\r\n"
            "comment a mesh, CRLF, with normals and alpha\r\n"
            "element vertex 3\r\n"
            "property float x\r\nproperty float y\r\nproperty float z\r\n"
            "property float nx\r\nproperty float ny\r\nproperty float nz\r\n"
            "property uchar red\r\nproperty uchar green\r\n"
            "property uchar blue\r\nproperty uchar alpha\r\n"
            "element face 1\r\n"
            "property list uchar int vertex_indices\r\n"
            "end_header\r\n"
            "0 0 0 0 0 1 255 0 0 255\r\n"
            "1.5 0 0 0 0 1 0 255 0 255\r\n"
            "0 -2.25 1e3 0 0 1 1 2 3 128\r\n"
            "3 0 1 2\r\n");
  const PointCloud cloud = ReadPly(path);
  ASSERT_EQ(cloud.xyz.size(), 3u);
  EXPECT_EQ(cloud.xyz[2], Eigen::Vector3f(0, -2.25f, 1000));
  ASSERT_EQ(cloud.rgb.size(), 3u);
  EXPECT_EQ(cloud.rgb[0], (std::array<uint8_t, 3>{255, 0, 0}));
  EXPECT_EQ(cloud.rgb[2], (std::array<uint8_t, 3>{1, 2, 3}));
}

TEST_F(PlyIoTest, ReadsBigEndianDoubles) {
  std::string bytes =
      "ply\nformat binary_big_endian 1.0\nelement vertex 2\n"
      "property double x\nproperty double y\nproperty double z\n"
      "end_header\n";
  for (double v : {1.0, -2.0, 3.5, 4.0, 5.0, -6.25}) {
    uint64_t bits;
    std::memcpy(&bits, &v, sizeof(bits));
    for (int i = 7; i >= 0; --i) bytes += static_cast<char>(bits >> (8 * i));
  }
  WriteText(Path("be.ply"), bytes);
  const PointCloud cloud = ReadPly(Path("be.ply"));
  ASSERT_EQ(cloud.xyz.size(), 2u);
  // Small doubles need no offset.
  EXPECT_EQ(cloud.offset, Eigen::Vector3d::Zero());
  EXPECT_EQ(cloud.xyz[0], Eigen::Vector3f(1, -2, 3.5f));
  EXPECT_EQ(cloud.xyz[1], Eigen::Vector3f(4, 5, -6.25f));
  EXPECT_TRUE(cloud.rgb.empty());
}

TEST_F(PlyIoTest, DoublePlyKeepsUtmCoordinatesToAMillimetre) {
  // UTM 33N at Lund: float32 steps 0.5 m at 6.17e6; the file holds
  // doubles, our reader an offset and floats relative to it.
  const std::vector<Eigen::Vector3d> xyz = {{386557.6603, 6173999.5898, 36.78},
                                            {386557.6614, 6173999.5911, 36.79},
                                            {385519.6541, 6174853.2724, -4.12}};
  const std::vector<std::array<uint8_t, 3>> rgb = {
      {{1, 2, 3}}, {{4, 5, 6}}, {{7, 8, 9}}};
  WriteDoublePly(xyz, rgb,
                 {"crs EPSG:32633 (WGS 84 / UTM zone 33N)", "units metre"},
                 Path("utm.ply"));
  const std::string text = ReadText(Path("utm.ply"));
  EXPECT_NE(text.find("property double x\n"), std::string::npos);
  EXPECT_NE(text.find("comment crs EPSG:32633"), std::string::npos);
  const PointCloud cloud = ReadPly(Path("utm.ply"));
  ASSERT_EQ(cloud.xyz.size(), 3u);
  EXPECT_EQ(cloud.offset, Eigen::Vector3d(386558, 6174000, 37));
  for (size_t i = 0; i < 3; ++i) {
    EXPECT_LT((cloud.xyz[i].cast<double>() + cloud.offset - xyz[i]).norm(),
              1e-3)
        << i;
    EXPECT_EQ(cloud.rgb[i], rgb[i]);
  }
  // The two points 1.7 mm apart stay apart (float32 would merge them).
  EXPECT_GT((cloud.xyz[1] - cloud.xyz[0]).norm(), 1.2e-3);
  EXPECT_EQ(cloud.comments.size(), 3u);  // "written by Vantage" first
  EXPECT_EQ(cloud.comments[1], "crs EPSG:32633 (WGS 84 / UTM zone 33N)");
}

TEST_F(PlyIoTest, CloudFromReconstructionFollowsPointIds) {
  Reconstruction reconstruction;
  for (int i = 0; i < 3; ++i) {
    Point3D point;
    point.xyz = Eigen::Vector3d(i, 2 * i, 0.1 * i);
    point.color = {static_cast<uint8_t>(10 * i), 20, 30};
    reconstruction.AddPoint(point);
  }
  const PointCloud cloud = CloudFromReconstruction(reconstruction);
  ASSERT_EQ(cloud.xyz.size(), 3u);
  ASSERT_EQ(cloud.rgb.size(), 3u);
  EXPECT_EQ(cloud.xyz[2], Eigen::Vector3f(2, 4, 0.2f));
  EXPECT_EQ(cloud.rgb[1], (std::array<uint8_t, 3>{10, 20, 30}));
}

TEST_F(PlyIoTest, WriteRejectsMismatchedColours) {
  PointCloud cloud = ColouredCloud(5);
  cloud.rgb.pop_back();
  const std::string path = Path("bad.ply");
  EXPECT_THROW(WritePly(cloud, path), InputError);
  EXPECT_FALSE(fs::exists(path));
  EXPECT_FALSE(fs::exists(path + ".tmp"));
}

TEST_F(PlyIoTest, WriteIntoAMissingFolderThrows) {
  EXPECT_THROW(WritePly(ColouredCloud(5), Path("no/such/dir/a.ply")), IoError);
}

// The same small cloud in the layouts other tools write: ASCII with
// normals, alpha, comments and faces (MeshLab); big-endian doubles with an
// extra property and faces; little-endian with float colours in 0..1.
class PlyLayouts {
 public:
  PlyLayouts() {
    for (int i = 0; i < 7; ++i) {
      // Values exact in float, so every layout must give the same bits.
      cloud_.xyz.emplace_back(0.5f * i - 1.25f, 100.0f + i, -0.125f * i);
      cloud_.rgb.push_back({static_cast<uint8_t>(40 * i), 255, 0});
    }
  }
  const PointCloud& cloud() const { return cloud_; }

  std::string Ascii() const {
    std::ostringstream out;
    out << "ply\nformat ascii 1.0\ncomment VCGLIB generated\n"
           "obj_info a note\nelement vertex "
        << cloud_.xyz.size()
        << "\nproperty float x\nproperty float y\nproperty float z\n"
           "property float nx\nproperty float ny\nproperty float nz\n"
           "property uchar red\nproperty uchar green\nproperty uchar blue\n"
           "property uchar alpha\nelement face 2\n"
           "property list uchar int vertex_indices\nend_header\n";
    out.precision(9);
    for (size_t i = 0; i < cloud_.xyz.size(); ++i) {
      const Eigen::Vector3f& p = cloud_.xyz[i];
      out << p.x() << " " << p.y() << " " << p.z() << " 0 0 1 "
          << int{cloud_.rgb[i][0]} << " " << int{cloud_.rgb[i][1]} << " "
          << int{cloud_.rgb[i][2]} << " 255\n";
    }
    out << "3 0 1 2\n3 2 3 4\n";
    return out.str();
  }

  std::string BigEndianDoubles() const {
    std::string out =
        "ply\nformat binary_big_endian 1.0\ncomment CloudCompare-like\n"
        "element vertex " +
        std::to_string(cloud_.xyz.size()) +
        "\nproperty double x\nproperty double y\nproperty double z\n"
        "property uchar red\nproperty uchar green\nproperty uchar blue\n"
        "property float scalar_quality\nelement face 1\n"
        "property list uchar int vertex_indices\nend_header\n";
    for (size_t i = 0; i < cloud_.xyz.size(); ++i) {
      for (int k = 0; k < 3; ++k)
        Put<uint64_t>(double{cloud_.xyz[i][k]}, true, &out);
      for (int c = 0; c < 3; ++c) out += static_cast<char>(cloud_.rgb[i][c]);
      Put<uint32_t>(0.75f, true, &out);
    }
    out += '\3';
    for (int v : {0, 1, 2}) Put<uint32_t>(v, true, &out);
    return out;
  }

  std::string LittleEndianFloatColour() const {
    std::string out =
        "ply\nformat binary_little_endian 1.0\nelement vertex " +
        std::to_string(cloud_.xyz.size()) +
        "\nproperty float x\nproperty float y\nproperty float z\n"
        "property float red\nproperty float green\nproperty float blue\n"
        "property uchar alpha\nend_header\n";
    for (size_t i = 0; i < cloud_.xyz.size(); ++i) {
      for (int k = 0; k < 3; ++k) Put<uint32_t>(cloud_.xyz[i][k], false, &out);
      for (int c = 0; c < 3; ++c) {
        Put<uint32_t>(cloud_.rgb[i][c] / 255.0f, false, &out);
      }
      out += '\xff';
    }
    return out;
  }

 private:
  // Appends `value` (a float, a double or an int, stored as Bits' size).
  template <typename Bits, typename T>
  static void Put(T value, bool big_endian, std::string* out) {
    Bits bits;
    if constexpr (std::is_integral_v<T>) {
      bits = static_cast<Bits>(value);
    } else {
      static_assert(sizeof(T) == sizeof(Bits));
      std::memcpy(&bits, &value, sizeof(bits));
    }
    for (size_t i = 0; i < sizeof(Bits); ++i) {
      const size_t k = big_endian ? sizeof(Bits) - 1 - i : i;
      *out += static_cast<char>(bits >> (8 * k));
    }
  }

  PointCloud cloud_;
};

TEST_F(PlyIoTest, AsciiBigEndianAndFloatColourLayoutsReadTheSame) {
  const PlyLayouts layouts;
  WriteText(Path("ascii.ply"), layouts.Ascii());
  WriteText(Path("be.ply"), layouts.BigEndianDoubles());
  WriteText(Path("le.ply"), layouts.LittleEndianFloatColour());
  for (const char* name : {"ascii.ply", "be.ply", "le.ply"}) {
    SCOPED_TRACE(name);
    ExpectSameCloud(layouts.cloud(), ReadPly(Path(name)));
  }
}

TEST_F(PlyIoTest, AssimpAgreesOnAsciiAndBigEndian) {
  const PlyLayouts layouts;
  WriteText(Path("ascii.ply"), layouts.Ascii());
  WriteText(Path("be.ply"), layouts.BigEndianDoubles());
  for (const char* name : {"ascii.ply", "be.ply"}) {
    SCOPED_TRACE(name);
    const PointCloud ours = ReadPly(Path(name));
    Assimp::Importer importer;
    const aiScene* scene = importer.ReadFile(Path(name), 0);
    ASSERT_NE(scene, nullptr) << importer.GetErrorString();
    // assimp splits faces and the points they leave out into meshes; what
    // matters is that every vertex is there with its value.
    std::vector<std::array<float, 3>> theirs;
    for (unsigned m = 0; m < scene->mNumMeshes; ++m) {
      const aiMesh* mesh = scene->mMeshes[m];
      for (unsigned i = 0; i < mesh->mNumVertices; ++i) {
        theirs.push_back(
            {mesh->mVertices[i].x, mesh->mVertices[i].y, mesh->mVertices[i].z});
      }
    }
    for (const Eigen::Vector3f& p : ours.xyz) {
      EXPECT_NE(std::find(theirs.begin(), theirs.end(),
                          std::array<float, 3>{p.x(), p.y(), p.z()}),
                theirs.end())
          << p.transpose();
    }
  }
}

TEST_F(PlyIoTest, ReadsAMillionPointsQuickly) {
  PointCloud cloud;
  for (int i = 0; i < 1'000'000; ++i) {
    cloud.xyz.emplace_back(i * 1e-3f, (i % 1000) * 1e-2f, 0.5f);
    cloud.rgb.push_back({static_cast<uint8_t>(i), 2, 3});
  }
  WritePly(cloud, Path("big.ply"));
  const auto start = std::chrono::steady_clock::now();
  const PointCloud read = ReadPly(Path("big.ply"));
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start)
          .count();
  ASSERT_EQ(read.xyz.size(), cloud.xyz.size());
  EXPECT_EQ(read.xyz.back(), cloud.xyz.back());
  EXPECT_EQ(read.rgb[777], cloud.rgb[777]);
  // Well under a second on one core; the limit leaves room for a busy
  // machine. Not under ASan/UBSan, whose instrumentation is several times
  // slower: that build checks memory, not speed.
#ifndef __SANITIZE_ADDRESS__  // gcc's -fsanitize=address (tools/test)
  EXPECT_LT(seconds, 1.0);
#endif
  std::printf("ReadPly: 1M coloured points in %.3f s\n", seconds);
}

// --- Malformed input ------------------------------------------------------

TEST_F(PlyIoTest, TruncatedBinaryBody) {
  WritePly(ColouredCloud(100), Path("full.ply"));
  const std::string bytes = ReadText(Path("full.ply"));
  const size_t header_size = bytes.find("end_header\n") + 11;
  ExpectError("cut.ply", bytes.substr(0, header_size + 50 * 15 + 7),
              {"truncated PLY data", "'vertex' record 50 of 100"});
}

TEST_F(PlyIoTest, TruncatedHeader) {
  // assimp 5.2 never returns from a header cut like this.
  ExpectError("cut_header.ply",
              "ply\nformat binary_little_endian 1.0\nelement vertex 10\npro",
              {"truncated PLY header"});
}

TEST_F(PlyIoTest, TruncatedAsciiBody) {
  ExpectError("cut_ascii.ply",
              "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n"
              "property float y\nproperty float z\nend_header\n0 0 0\n1 1",
              {"truncated PLY data", "record 1 of 3"});
}

TEST_F(PlyIoTest, TruncatedFaces) {
  ExpectError("cut_faces.ply",
              "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n"
              "property float y\nproperty float z\nelement face 1\n"
              "property list uchar int vertex_indices\nend_header\n"
              "0 0 0\n1 0 0\n0 1 0\n3 0 1",
              {"truncated PLY data", "'face' record 0 of 1"});
}

TEST_F(PlyIoTest, BadAsciiNumber) {
  ExpectError("bad_number.ply",
              "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\n"
              "property float y\nproperty float z\nend_header\n0 zero 0\n",
              {"bad number 'zero'"});
}

TEST_F(PlyIoTest, ZeroVertices) {
  ExpectError("empty_cloud.ply",
              "ply\nformat ascii 1.0\nelement vertex 0\nproperty float x\n"
              "property float y\nproperty float z\nend_header\n",
              {"no vertices"});
}

// Found by fuzzing: records of no properties take no bytes, so a huge
// count "fits" in any file and walking it hung the reader.
TEST_F(PlyIoTest, ElementWithoutPropertiesIsRefusedAtOnce) {
  ExpectError("empty_records.ply",
              "ply\nformat ascii 1.0\nelement junk 2222222222222222222\n"
              "element vertex 1\nproperty float x\nproperty float y\n"
              "property float z\nend_header\n1 2 3\n",
              {"element 'junk' has 2222222222222222222 records but no "
               "properties"});
}

TEST_F(PlyIoTest, FacesOnly) {
  ExpectError("faces.ply",
              "ply\nformat ascii 1.0\nelement face 1\n"
              "property list uchar int vertex_indices\nend_header\n3 0 1 2\n",
              {"no vertex element"});
}

TEST_F(PlyIoTest, NotAPlyFile) {
  ExpectError("points.ply", "v 0 0 0\nv 1 0 0\n", {"not a PLY file"});
}

TEST_F(PlyIoTest, EmptyFile) { ExpectError("empty.ply", "", {"empty file"}); }

TEST_F(PlyIoTest, MissingFile) {
  ExpectErrorForFile(Path("missing.ply"),
                     {"cannot open: No such file or directory"});
}

}  // namespace
}  // namespace vantage
