// The reading half of io/models/colmap_binary_model.h. As strict as the
// text reader: a truncated file, a count the file cannot hold, a
// non-finite number, an unknown camera model or a track that disagrees
// with its 2D points is an InputError naming the file and the byte offset.
#include <ceres/rotation.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

#include "io/models/colmap_binary_model.h"
#include "pipeline/base/error.h"

namespace vantage {
namespace {

constexpr uint64_t kNoPoint = ~uint64_t{0};  // COLMAP's kInvalidPoint3DId

// A whole file in memory, read front to back (little-endian, as COLMAP
// writes it on every machine we build for).
class BinaryReader {
 public:
  explicit BinaryReader(std::string path) : path_(std::move(path)) {
    std::ifstream in(path_, std::ios::binary);
    if (!in) throw InputError(path_ + ": cannot open");
    bytes_.assign(std::istreambuf_iterator<char>(in),
                  std::istreambuf_iterator<char>());
    if (in.bad()) throw InputError(path_ + ": read failed");
  }

  [[noreturn]] void Fail(const std::string& problem) const {
    throw InputError(path_ + ": byte " + std::to_string(field_start_) + ": " +
                     problem);
  }

  template <typename T>
  T Read(const char* what) {
    field_start_ = offset_;
    T value;
    if (bytes_.size() - offset_ < sizeof(T)) {
      Fail(std::string("truncated file (reading ") + what + ")");
    }
    std::memcpy(&value, bytes_.data() + offset_, sizeof(T));
    offset_ += sizeof(T);
    return value;
  }

  double Number(const char* what) {
    const double value = Read<double>(what);
    if (!std::isfinite(value)) Fail(std::string("non-finite ") + what);
    return value;
  }

  // A count of records of at least `min_record_bytes` each: one the rest
  // of the file cannot hold is a corrupt count, not a reason to allocate.
  uint64_t Count(const char* what, size_t min_record_bytes) {
    const uint64_t n = Read<uint64_t>(what);
    if (n > (bytes_.size() - offset_) / min_record_bytes) {
      Fail(std::string(what) + " " + std::to_string(n) +
           " is more than the file holds");
    }
    return n;
  }

  std::string NulTerminated(const char* what) {
    field_start_ = offset_;
    const void* end =
        std::memchr(bytes_.data() + offset_, '\0', bytes_.size() - offset_);
    if (end == nullptr)
      Fail(std::string("truncated file (reading ") + what + ")");
    const size_t length =
        static_cast<const char*>(end) - bytes_.data() - offset_;
    std::string text(bytes_.data() + offset_, length);
    offset_ += length + 1;
    return text;
  }

  void ExpectEnd() {
    field_start_ = offset_;
    if (offset_ != bytes_.size()) {
      Fail(std::to_string(bytes_.size() - offset_) + " bytes of trailing data");
    }
  }

  const std::string& path() const { return path_; }

 private:
  std::string path_;
  std::vector<char> bytes_;
  size_t offset_ = 0;
  size_t field_start_ = 0;  // of the field read last: where errors point
};

// COLMAP's model ids (colmap/base/camera_models.h) of the models we read;
// SIMPLE_PINHOLE (0: f cx cy) is read as the equivalent PINHOLE.
Camera ReadCamera(BinaryReader& in) {
  Camera camera;
  camera.camera_id = in.Read<uint32_t>("camera id");
  const int32_t model = in.Read<int32_t>("camera model");
  const std::optional<CameraModelId> ours = ModelFromColmapId(model);
  if (!ours) {
    in.Fail("unsupported camera model id " + std::to_string(model) +
            " (supported: SIMPLE_PINHOLE 0, PINHOLE 1, SIMPLE_RADIAL 2, "
            "RADIAL 3)");
  }
  camera.model = *ours;
  const uint64_t width = in.Read<uint64_t>("width");
  const uint64_t height = in.Read<uint64_t>("height");
  if (width < 1 || height < 1 || width > (1u << 30) || height > (1u << 30)) {
    in.Fail("bad image size " + std::to_string(width) + "x" +
            std::to_string(height));
  }
  camera.width = static_cast<int>(width);
  camera.height = static_cast<int>(height);
  const int num_params = model == 0 ? 3 : ModelInfo(camera.model).num_params;
  for (int i = 0; i < num_params; ++i) {
    camera.params.push_back(in.Number("camera parameter"));
  }
  if (model == 0) {
    camera.params = {camera.params[0], camera.params[0], camera.params[1],
                     camera.params[2]};
  }
  return camera;
}

class ColmapBinaryReader {
 public:
  explicit ColmapBinaryReader(const std::string& dir) : dir_(dir) {}

  Reconstruction Read() {
    ReadCameras();
    ReadImages();
    ReadPoints();
    CheckEveryLinkUsed();
    return std::move(reconstruction_);
  }

 private:
  std::string PathOf(const char* file) const {
    return (std::filesystem::path(dir_) / file).string();
  }

  void ReadCameras() {
    BinaryReader in(PathOf("cameras.bin"));
    const uint64_t n = in.Count("camera count", 24);
    for (uint64_t i = 0; i < n; ++i) {
      const Camera camera = ReadCamera(in);
      if (!camera_ids_.emplace(camera.camera_id, 0).second) {
        in.Fail("duplicate camera id " + std::to_string(camera.camera_id));
      }
      camera_ids_[camera.camera_id] = reconstruction_.AddCamera(camera);
    }
    in.ExpectEnd();
  }

  void ReadImages() {
    BinaryReader in(PathOf("images.bin"));
    const uint64_t n = in.Count("image count", 73);
    for (uint64_t i = 0; i < n; ++i) {
      const ImageId colmap_id = in.Read<uint32_t>("image id");
      double q[4];
      for (double& value : q) value = in.Number("quaternion component");
      const double norm =
          std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
      if (!(norm > 1e-12)) in.Fail("zero quaternion");
      for (double& value : q) value /= norm;
      Image image;
      ceres::QuaternionToAngleAxis(q, image.pose.angle_axis());
      for (int k = 0; k < 3; ++k) {
        image.pose.translation()[k] = in.Number("translation component");
      }
      const CameraId camera_id = in.Read<uint32_t>("camera id");
      const auto camera = camera_ids_.find(camera_id);
      if (camera == camera_ids_.end()) {
        in.Fail("camera id " + std::to_string(camera_id) +
                " is not in cameras.bin");
      }
      image.camera_id = camera->second;
      image.name = in.NulTerminated("image name");
      if (image.name.empty()) in.Fail("empty image name");
      image.image_id = colmap_id;
      if (image_ids_.count(colmap_id)) {
        in.Fail("duplicate image id " + std::to_string(colmap_id));
      }
      const uint64_t points = in.Count("2D point count", 24);
      std::vector<uint64_t> links;
      for (uint64_t k = 0; k < points; ++k) {
        Observation obs;
        obs.xy.x() = in.Number("x of a 2D point");
        obs.xy.y() = in.Number("y of a 2D point");
        links.push_back(in.Read<uint64_t>("3D point id of a 2D point"));
        image.observations.push_back(obs);
      }
      const ImageId id = reconstruction_.AddImage(std::move(image));
      image_ids_.emplace(colmap_id, id);
      links_.emplace(id, std::move(links));
      linked_.emplace(id, std::vector<bool>(links_.at(id).size(), false));
    }
    in.ExpectEnd();
  }

  void ReadPoints() {
    BinaryReader in(PathOf("points3D.bin"));
    std::unordered_map<uint64_t, Point3DId> point_ids;
    const uint64_t n = in.Count("3D point count", 51);
    for (uint64_t i = 0; i < n; ++i) {
      const uint64_t colmap_id = in.Read<uint64_t>("3D point id");
      Point3D point;
      for (int k = 0; k < 3; ++k) point.xyz[k] = in.Number("coordinate");
      for (int c = 0; c < 3; ++c) point.color[c] = in.Read<uint8_t>("colour");
      point.error = in.Read<double>("error");  // -1 and NaN: unknown
      if (!point_ids.emplace(colmap_id, 0).second) {
        in.Fail("duplicate 3D point id " + std::to_string(colmap_id));
      }
      const Point3DId id = reconstruction_.AddPoint(point);
      point_ids[colmap_id] = id;
      const uint64_t length = in.Count("track length", 8);
      for (uint64_t k = 0; k < length; ++k) {
        const ImageId image_id = in.Read<uint32_t>("track image id");
        const Point2DIdx idx = in.Read<uint32_t>("track 2D point index");
        Link(colmap_id, id, image_id, idx, in);
      }
    }
    in.ExpectEnd();
  }

  void Link(uint64_t colmap_point_id, Point3DId point_id, ImageId colmap_image,
            Point2DIdx idx, const BinaryReader& in) {
    const std::string element = "track element (" +
                                std::to_string(colmap_image) + ", " +
                                std::to_string(idx) + ")";
    const auto image = image_ids_.find(colmap_image);
    if (image == image_ids_.end()) {
      in.Fail(element + ": image " + std::to_string(colmap_image) +
              " is not in images.bin");
    }
    const std::vector<uint64_t>& links = links_.at(image->second);
    if (idx >= links.size()) {
      in.Fail(element + ": image " + std::to_string(colmap_image) +
              " has only " + std::to_string(links.size()) + " 2D points");
    }
    if (links[idx] != colmap_point_id) {
      in.Fail(element + " of 3D point " + std::to_string(colmap_point_id) +
              ": images.bin gives that 2D point " +
              (links[idx] == kNoPoint
                   ? std::string("no 3D point")
                   : "3D point " + std::to_string(links[idx])));
    }
    std::vector<bool>& linked = linked_.at(image->second);
    if (linked[idx]) in.Fail(element + " is listed twice");
    linked[idx] = true;
    reconstruction_.AddTrackElement(point_id, image->second, idx);
  }

  void CheckEveryLinkUsed() const {
    for (const auto& [image_id, links] : links_) {
      const std::vector<bool>& linked = linked_.at(image_id);
      for (size_t idx = 0; idx < links.size(); ++idx) {
        if (links[idx] != kNoPoint && !linked[idx]) {
          throw InputError(PathOf("images.bin") + ": image " +
                           reconstruction_.image(image_id).name +
                           ": 2D point " + std::to_string(idx) +
                           " refers to 3D point " + std::to_string(links[idx]) +
                           ", whose track in points3D.bin does not list it");
        }
      }
    }
  }

  std::string dir_;
  Reconstruction reconstruction_;
  std::unordered_map<CameraId, CameraId> camera_ids_;  // COLMAP's -> ours
  std::unordered_map<ImageId, ImageId> image_ids_;     // COLMAP's -> ours
  // By our image id (ordered: the first problem found is always the same):
  // each 2D point's 3D point id as images.bin has it, and whether a track
  // listed it.
  std::map<ImageId, std::vector<uint64_t>> links_;
  std::map<ImageId, std::vector<bool>> linked_;
};

}  // namespace

Reconstruction ReadColmapBinary(const std::string& dir) {
  return ColmapBinaryReader(dir).Read();
}

}  // namespace vantage
