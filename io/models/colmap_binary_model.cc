#include "io/models/colmap_binary_model.h"

#include <cstring>
#include <filesystem>
#include <limits>
#include <type_traits>

#include "io/files/output_file.h"
#include "io/models/colmap_model_parts.h"

namespace vantage {
namespace {

static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__,
              "COLMAP's binary model is little-endian; this writer copies "
              "numbers as they are in memory");

using io_internal::ChunkedWriter;
using io_internal::IsWritten;
using io_internal::NumWrittenElements;
using io_internal::OutputFile;

// COLMAP's kInvalidPoint3DId.
constexpr uint64_t kNoPoint = std::numeric_limits<uint64_t>::max();

class BinaryFile {
 public:
  explicit BinaryFile(const std::string& path)
      : file_(path, OutputFile::Compression::kNone), out_(&file_) {}
  template <typename T>
  BinaryFile& Put(T value) {
    static_assert(std::is_arithmetic_v<T>);
    char bytes[sizeof(T)];
    std::memcpy(bytes, &value, sizeof(T));
    out_.Append(std::string_view(bytes, sizeof(T)));
    return *this;
  }
  BinaryFile& PutString(const std::string& text) {
    out_.Append(text);
    out_.Append(std::string_view("\0", 1));
    return *this;
  }
  void Commit() {
    out_.Flush();
    file_.Commit();
  }

 private:
  OutputFile file_;
  ChunkedWriter out_;
};

void WriteCameras(const Reconstruction& reconstruction,
                  const std::string& path) {
  BinaryFile out(path);
  out.Put<uint64_t>(reconstruction.cameras().size());
  for (const auto& [camera_id, camera] : reconstruction.cameras()) {
    out.Put<uint32_t>(camera_id)
        .Put<int32_t>(
            // PrepareColmapFolder refused BAL cameras already.
            ColmapModelId(camera.model).value_or(-1))
        .Put<uint64_t>(camera.width)
        .Put<uint64_t>(camera.height);
    for (double param : camera.params) out.Put<double>(param);
  }
  out.Commit();
}

void WriteImages(const Reconstruction& reconstruction,
                 const std::string& path) {
  BinaryFile out(path);
  out.Put<uint64_t>(reconstruction.NumRegisteredImages());
  for (const auto& [image_id, image] : reconstruction.images()) {
    if (!image.registered) continue;
    out.Put<uint32_t>(image_id);
    for (double q : io_internal::ColmapQuaternion(image.pose)) {
      out.Put<double>(q);
    }
    for (int i = 0; i < 3; ++i) out.Put<double>(image.pose.translation()[i]);
    out.Put<uint32_t>(image.camera_id).PutString(image.name);
    out.Put<uint64_t>(image.observations.size());
    for (const Observation& obs : image.observations) {
      out.Put<double>(obs.xy.x()).Put<double>(obs.xy.y());
      out.Put<uint64_t>(obs.HasPoint3D() ? obs.point3d_id : kNoPoint);
    }
  }
  out.Commit();
}

void WritePoints(const Reconstruction& reconstruction,
                 const std::string& path) {
  uint64_t count = 0;
  for (const auto& [point_id, point] : reconstruction.points()) {
    count += NumWrittenElements(reconstruction, point) > 0;
  }
  BinaryFile out(path);
  out.Put<uint64_t>(count);
  for (const auto& [point_id, point] : reconstruction.points()) {
    const size_t n = NumWrittenElements(reconstruction, point);
    if (n == 0) continue;
    out.Put<uint64_t>(point_id);
    for (int i = 0; i < 3; ++i) out.Put<double>(point.xyz[i]);
    for (int c = 0; c < 3; ++c) out.Put<uint8_t>(point.color[c]);
    out.Put<double>(point.error).Put<uint64_t>(n);
    for (const TrackElement& el : point.track) {
      if (!IsWritten(reconstruction, el.image_id)) continue;
      out.Put<uint32_t>(el.image_id).Put<uint32_t>(el.point2d_idx);
    }
  }
  out.Commit();
}

}  // namespace

void WriteColmapBinary(const Reconstruction& reconstruction,
                       const std::string& dir) {
  io_internal::PrepareColmapFolder(reconstruction, dir);
  const std::filesystem::path folder(dir);
  WriteCameras(reconstruction, (folder / "cameras.bin").string());
  WriteImages(reconstruction, (folder / "images.bin").string());
  WritePoints(reconstruction, (folder / "points3D.bin").string());
}

}  // namespace vantage
