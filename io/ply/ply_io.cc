// PLY point clouds, written and read by our own small PLY code instead of
// assimp. assimp 5.2.5 (Debian 12) is unusable for this in both directions:
//  - its "plyb" exporter declares `property uchar red/green/blue/alpha` but
//    writes four 32-bit floats per colour (assimp issue #3827, fixed upstream
//    by PR #5608 in 2024), so every reader, assimp included, decodes garbage
//    from the first coloured vertex on; it also refuses a face-less mesh;
//  - its importer loops forever on a header cut before "end_header",
//    accepts a truncated body without an error, and drops the first body
//    byte of a binary file when that byte is '\n' (assimp issue #5341),
//    shifting every value after it.
// The files written here have the plain vertex-only layout of COLMAP's
// points3D.ply (no face element), which MeshLab, CloudCompare and Open3D
// read; the tests check that assimp's importer reads them back exactly.
#include "io/ply/ply_io.h"

#include <sys/stat.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>

#include "io/files/output_file.h"
#include "io/ply/ply_format.h"
#include "pipeline/base/error.h"

namespace vantage {
namespace {

using io_internal::ChunkedWriter;
using io_internal::OutputFile;
using io_internal::PlyBodyReader;
using io_internal::PlyElement;
using io_internal::PlyHeader;
using io_internal::PlyType;

void PutFloatLittleEndian(float value, char* out) {
  uint32_t bits;
  std::memcpy(&bits, &value, sizeof(bits));
  for (int i = 0; i < 4; ++i) out[i] = static_cast<char>(bits >> (8 * i));
}

std::string ReadWholeFile(const std::string& path) {
  std::unique_ptr<FILE, int (*)(FILE*)> file(std::fopen(path.c_str(), "rb"),
                                             &std::fclose);
  if (!file) throw InputError(path + ": cannot open: " + std::strerror(errno));
  struct stat info = {};
  if (fstat(fileno(file.get()), &info) == 0 && S_ISDIR(info.st_mode)) {
    throw InputError(path + ": cannot open: " + std::strerror(EISDIR));
  }
  // One read into a buffer of the file's size (growing a string chunk by
  // chunk copied a 1M-point file several times over).
  std::string data;
  if (info.st_size > 0) {
    data.resize(static_cast<size_t>(info.st_size));
    data.resize(std::fread(data.data(), 1, data.size(), file.get()));
  }
  char chunk[1 << 16];
  size_t n;
  while ((n = std::fread(chunk, 1, sizeof(chunk), file.get())) > 0) {
    data.append(chunk, n);  // a file that grew meanwhile, or a pipe
  }
  if (std::ferror(file.get())) {
    throw InputError(path + ": cannot read: " + std::strerror(errno));
  }
  return data;
}

// Colours are stored as integers 0..255 by nearly every writer and as
// floats in 0..1 by a few.
uint8_t ToColour(double value, PlyType type) {
  if (type == PlyType::kFloat32 || type == PlyType::kFloat64) {
    value *= 255.0;
  }
  if (!(value > 0)) return 0;  // also NaN
  return static_cast<uint8_t>(std::lround(std::min(value, 255.0)));
}

// The offset of a double-precision cloud whose coordinates float32 cannot
// hold to a millimetre (its step reaches 1 mm at 8,192 units from zero):
// its first point, rounded to whole units so that it reads well. None for
// a cloud near its origin or a non-finite first point.
Eigen::Vector3d RoundedOffset(const Eigen::Vector3d& first) {
  constexpr double kFloatMillimetreRange = 8192;
  if (!first.allFinite() ||
      first.cwiseAbs().maxCoeff() < kFloatMillimetreRange) {
    return Eigen::Vector3d::Zero();
  }
  return first.array().round().matrix();
}

void PutDoubleLittleEndian(double value, char* out) {
  uint64_t bits;
  std::memcpy(&bits, &value, sizeof(bits));
  for (int i = 0; i < 8; ++i) out[i] = static_cast<char>(bits >> (8 * i));
}

// Indices of the colour properties of the vertex element, if all three exist.
bool FindColour(const PlyElement& vertex, int index[3]) {
  static const char* const kNames[2][3] = {
      {"red", "green", "blue"},
      {"diffuse_red", "diffuse_green", "diffuse_blue"}};
  for (const auto& names : kNames) {
    for (int c = 0; c < 3; ++c) index[c] = vertex.FindScalar(names[c]);
    if (index[0] >= 0 && index[1] >= 0 && index[2] >= 0) return true;
  }
  return false;
}

// The fast path for binary vertices with no list property (every writer
// we know of): fixed-size records decoded in place, about 3x faster than
// record by record. False (nothing read) when a list property is present.
bool ReadFixedVertices(PlyBodyReader* body, const PlyElement& vertex,
                       const int xyz[3], const int* rgb, bool big_endian,
                       bool doubles, PointCloud* cloud) {
  std::vector<size_t> offset(vertex.properties.size());
  size_t record_size = 0;
  for (size_t p = 0; p < vertex.properties.size(); ++p) {
    if (vertex.properties[p].is_list) return false;
    offset[p] = record_size;
    record_size += io_internal::PlyTypeSize(vertex.properties[p].type);
  }
  const std::string_view records = body->TakeFixedRecords(vertex, record_size);
  const auto* bytes = reinterpret_cast<const unsigned char*>(records.data());
  auto value = [&](const unsigned char* record, int p) {
    return io_internal::DecodePlyValue(record + offset[p],
                                       vertex.properties[p].type, big_endian);
  };
  for (uint64_t i = 0; i < vertex.count; ++i) {
    const unsigned char* record = bytes + i * record_size;
    const Eigen::Vector3d p(value(record, xyz[0]), value(record, xyz[1]),
                            value(record, xyz[2]));
    if (i == 0 && doubles) cloud->offset = RoundedOffset(p);
    cloud->xyz.push_back((p - cloud->offset).cast<float>());
    if (rgb != nullptr) {
      std::array<uint8_t, 3> colour;
      for (int c = 0; c < 3; ++c) {
        colour[c] =
            ToColour(value(record, rgb[c]), vertex.properties[rgb[c]].type);
      }
      cloud->rgb.push_back(colour);
    }
  }
  return true;
}

}  // namespace

void WritePly(const PointCloud& cloud, const std::string& path) {
  const bool has_rgb = !cloud.rgb.empty();
  if (has_rgb && cloud.rgb.size() != cloud.xyz.size()) {
    throw InputError(
        path + ": cannot write PLY: " + std::to_string(cloud.xyz.size()) +
        " points but " + std::to_string(cloud.rgb.size()) + " colours");
  }
  OutputFile file(path, OutputFile::Compression::kNone);
  ChunkedWriter out(&file);
  // An empty cloud is written too (a valid PLY); ReadPly refuses it, as the
  // reader's contract is to return at least one point.
  std::string header =
      "ply\n"
      "format binary_little_endian 1.0\n"
      "comment written by Vantage\n"
      "element vertex " +
      std::to_string(cloud.xyz.size()) +
      "\n"
      "property float x\n"
      "property float y\n"
      "property float z\n";
  if (has_rgb) {
    header +=
        "property uchar red\n"
        "property uchar green\n"
        "property uchar blue\n";
  }
  header += "end_header\n";
  out.Append(header);

  const size_t record_size = has_rgb ? 15 : 12;
  char record[15];
  for (size_t i = 0; i < cloud.xyz.size(); ++i) {
    for (int k = 0; k < 3; ++k) {
      PutFloatLittleEndian(cloud.xyz[i][k], record + 4 * k);
    }
    if (has_rgb) {
      for (int c = 0; c < 3; ++c) {
        record[12 + c] = static_cast<char>(cloud.rgb[i][c]);
      }
    }
    out.Append(std::string_view(record, record_size));
  }
  out.Flush();
  file.Commit();
}

PointCloud ReadPly(const std::string& path) {
  const std::string data = ReadWholeFile(path);
  const PlyHeader header = io_internal::ParsePlyHeader(data, path);
  const PlyElement* vertex = header.Find("vertex");
  if (vertex == nullptr || vertex->count == 0) {
    // A mesh's faces are no use without the vertices they index.
    const PlyElement* face = header.Find("face");
    const std::string what = vertex == nullptr
                                 ? "no vertex element"
                                 : "no vertices (element vertex 0)";
    if (face != nullptr && face->count > 0) {
      throw InputError(path + ": PLY has faces only (" +
                       std::to_string(face->count) + " faces, " + what + ")");
    }
    throw InputError(path + ": PLY has " + what);
  }
  const int xyz[3] = {vertex->FindScalar("x"), vertex->FindScalar("y"),
                      vertex->FindScalar("z")};
  for (int k = 0; k < 3; ++k) {
    if (xyz[k] < 0) {
      throw InputError(path + ": PLY vertex element has no '" +
                       std::string(1, static_cast<char>('x' + k)) +
                       "' property");
    }
  }
  int rgb[3];
  const bool has_rgb = FindColour(*vertex, rgb);

  PointCloud cloud;
  cloud.comments = header.comments;
  bool doubles = false;
  for (int k = 0; k < 3; ++k) {
    doubles |= vertex->properties[xyz[k]].type == PlyType::kFloat64;
  }
  // Each record takes at least a byte, so a lying count cannot make this
  // reserve more than the file could hold.
  const uint64_t capacity =
      std::min<uint64_t>(vertex->count, data.size() - header.body_offset);
  cloud.xyz.reserve(capacity);
  if (has_rgb) cloud.rgb.reserve(capacity);

  // Every element is walked, not only the vertices, so that a file cut in
  // its faces is reported as truncated too.
  PlyBodyReader body(data, header, path);
  std::vector<double> values;
  for (const PlyElement& element : header.elements) {
    values.assign(element.properties.size(), 0.0);
    const bool is_vertex = &element == vertex;
    if (is_vertex && header.format != io_internal::PlyFormat::kAscii &&
        ReadFixedVertices(
            &body, element, xyz, has_rgb ? rgb : nullptr,
            header.format == io_internal::PlyFormat::kBinaryBigEndian, doubles,
            &cloud)) {
      continue;
    }
    for (uint64_t i = 0; i < element.count; ++i) {
      body.ReadRecord(element, i, values.data());
      if (!is_vertex) continue;
      const Eigen::Vector3d p(values[xyz[0]], values[xyz[1]], values[xyz[2]]);
      if (i == 0 && doubles) cloud.offset = RoundedOffset(p);
      cloud.xyz.push_back((p - cloud.offset).cast<float>());
      if (has_rgb) {
        std::array<uint8_t, 3> colour;
        for (int c = 0; c < 3; ++c) {
          colour[c] = ToColour(values[rgb[c]], element.properties[rgb[c]].type);
        }
        cloud.rgb.push_back(colour);
      }
    }
  }
  return cloud;
}

void WriteDoublePly(const std::vector<Eigen::Vector3d>& xyz,
                    const std::vector<std::array<uint8_t, 3>>& rgb,
                    const std::vector<std::string>& comments,
                    const std::string& path) {
  if (rgb.size() != xyz.size()) {
    throw InputError(path +
                     ": cannot write PLY: " + std::to_string(xyz.size()) +
                     " points but " + std::to_string(rgb.size()) + " colours");
  }
  OutputFile file(path, OutputFile::Compression::kNone);
  ChunkedWriter out(&file);
  std::string header =
      "ply\n"
      "format binary_little_endian 1.0\n"
      "comment written by Vantage\n";
  for (const std::string& c : comments) {
    if (c.find('\n') != std::string::npos) {
      throw InputError(path + ": a PLY comment cannot hold a line break");
    }
    header += "comment " + c + "\n";
  }
  header += "element vertex " + std::to_string(xyz.size()) +
            "\n"
            "property double x\n"
            "property double y\n"
            "property double z\n"
            "property uchar red\n"
            "property uchar green\n"
            "property uchar blue\n"
            "end_header\n";
  out.Append(header);
  char record[27];
  for (size_t i = 0; i < xyz.size(); ++i) {
    for (int k = 0; k < 3; ++k)
      PutDoubleLittleEndian(xyz[i][k], record + 8 * k);
    for (int c = 0; c < 3; ++c) record[24 + c] = static_cast<char>(rgb[i][c]);
    out.Append(std::string_view(record, sizeof(record)));
  }
  out.Flush();
  file.Commit();
}

PointCloud CloudFromReconstruction(const Reconstruction& reconstruction) {
  PointCloud cloud;
  cloud.xyz.reserve(reconstruction.points().size());
  cloud.rgb.reserve(reconstruction.points().size());
  for (const auto& [point_id, point] : reconstruction.points()) {
    cloud.xyz.push_back(point.xyz.cast<float>());
    cloud.rgb.push_back(point.color);
  }
  return cloud;
}

}  // namespace vantage
