// The reading half of io/models/colmap_model.h. Stricter than COLMAP's own
// reader, which CHECK-fails or silently misreads on a bad line: every problem
// here is an InputError naming the file and the line.
#include <ceres/rotation.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <map>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

#include "io/files/line_reader.h"
#include "io/files/quote.h"
#include "io/models/colmap_model.h"
#include "pipeline/base/error.h"

namespace vantage {
namespace {

using io_internal::Fields;
using io_internal::LineReader;
using io_internal::QuoteForMessage;

constexpr int64_t kMaxId32 = 0xffffffffLL;

Camera ReadCameraLine(const std::string& line, const LineReader& reader) {
  Fields fields(line, reader);
  Camera camera;
  camera.camera_id =
      static_cast<CameraId>(fields.Integer("CAMERA_ID", 0, kMaxId32));
  const std::string model(fields.Word("MODEL"));
  camera.width = static_cast<int>(fields.Integer("WIDTH", 1, 1 << 30));
  camera.height = static_cast<int>(fields.Integer("HEIGHT", 1, 1 << 30));
  while (!fields.Done()) camera.params.push_back(fields.Number("parameter"));

  size_t expected = 0;
  if (model == "SIMPLE_PINHOLE") {
    // f cx cy: exactly PINHOLE with fx = fy = f.
    camera.model = CameraModelId::kPinhole;
    expected = 3;
  } else if (const auto id = ModelFromName(model);
             id && *id != CameraModelId::kBal) {
    camera.model = *id;
    expected = ModelInfo(*id).num_params;
  } else {
    reader.Fail("unsupported camera model " + QuoteForMessage(model) +
                " (supported: SIMPLE_PINHOLE, PINHOLE, SIMPLE_RADIAL, "
                "RADIAL)");
  }
  if (camera.params.size() != expected) {
    reader.Fail(model + " needs " + std::to_string(expected) +
                " parameters, found " + std::to_string(camera.params.size()));
  }
  if (model == "SIMPLE_PINHOLE") {
    camera.params = {camera.params[0], camera.params[0], camera.params[1],
                     camera.params[2]};
  }
  return camera;
}

// A 2D point's 3D point id as the file has it, before the points are read.
struct PendingLink {
  bool has_point = false;
  uint64_t colmap_point_id = 0;
  bool linked = false;
};

struct PendingImage {
  std::vector<PendingLink> links;  // one per 2D point
  int64_t line_number = 0;         // of the POINTS2D line
};

class ColmapTextReader {
 public:
  explicit ColmapTextReader(const std::string& dir) : dir_(dir) {}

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
    LineReader reader(PathOf("cameras.txt"));
    for (std::string line; reader.NextData(&line);) {
      const Camera camera = ReadCameraLine(line, reader);
      // Ids are kept where our Reconstruction allows (not 0, which COLMAP
      // files may use); the map covers the rest.
      if (!camera_ids_.emplace(camera.camera_id, 0).second) {
        reader.Fail("duplicate CAMERA_ID " + std::to_string(camera.camera_id));
      }
      camera_ids_[camera.camera_id] = reconstruction_.AddCamera(camera);
    }
  }

  void ReadImages() {
    LineReader reader(PathOf("images.txt"));
    for (std::string line; reader.NextData(&line);) {
      Fields fields(line, reader);
      const auto colmap_id =
          static_cast<ImageId>(fields.Integer("IMAGE_ID", 0, kMaxId32));
      double q[4];
      for (double& value : q) value = fields.Number("quaternion component");
      const double norm =
          std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
      if (!(norm > 1e-12)) reader.Fail("zero quaternion");
      for (double& value : q) value /= norm;
      Image image;
      ceres::QuaternionToAngleAxis(q, image.pose.angle_axis());
      for (int i = 0; i < 3; ++i) {
        image.pose.translation()[i] = fields.Number("translation component");
      }
      const auto camera_id = fields.Integer("CAMERA_ID", 0, kMaxId32);
      const auto camera = camera_ids_.find(static_cast<CameraId>(camera_id));
      if (camera == camera_ids_.end()) {
        reader.Fail("CAMERA_ID " + std::to_string(camera_id) +
                    " is not in cameras.txt");
      }
      image.camera_id = camera->second;
      image.name = std::string(fields.Rest("NAME"));
      image.image_id = colmap_id;
      if (image_ids_.count(colmap_id)) {
        reader.Fail("duplicate IMAGE_ID " + std::to_string(colmap_id));
      }

      // The POINTS2D line follows directly and may be empty.
      PendingImage pending;
      if (!reader.Next(&line)) {
        reader.Fail("image " + std::to_string(colmap_id) +
                    " has no POINTS2D line (truncated file)");
      }
      pending.line_number = reader.line_number();
      Fields points(line, reader);
      while (!points.Done()) {
        Observation obs;
        obs.xy.x() = points.Number("X of a 2D point");
        obs.xy.y() = points.Number("Y of a 2D point");
        PendingLink link;
        const int64_t point_id =
            points.Integer("POINT3D_ID of a 2D point", -1,
                           std::numeric_limits<int64_t>::max());
        link.has_point = point_id >= 0;
        link.colmap_point_id =
            static_cast<uint64_t>(std::max<int64_t>(0, point_id));
        image.observations.push_back(obs);
        pending.links.push_back(link);
      }
      const ImageId id = reconstruction_.AddImage(std::move(image));
      image_ids_.emplace(colmap_id, id);
      pending_.emplace(id, std::move(pending));
    }
  }

  void ReadPoints() {
    LineReader reader(PathOf("points3D.txt"));
    std::unordered_map<uint64_t, Point3DId> point_ids;
    for (std::string line; reader.NextData(&line);) {
      Fields fields(line, reader);
      const uint64_t colmap_id = fields.Unsigned("POINT3D_ID");
      Point3D point;
      for (int i = 0; i < 3; ++i) point.xyz[i] = fields.Number("coordinate");
      for (int c = 0; c < 3; ++c) {
        point.color[c] = static_cast<uint8_t>(fields.Integer("colour", 0, 255));
      }
      point.error = fields.Number("ERROR");
      if (point_ids.count(colmap_id)) {
        reader.Fail("duplicate POINT3D_ID " + std::to_string(colmap_id));
      }
      const Point3DId id = reconstruction_.AddPoint(point);
      point_ids.emplace(colmap_id, id);
      while (!fields.Done()) {
        const auto image_id = static_cast<ImageId>(
            fields.Integer("IMAGE_ID of a track element", 0, kMaxId32));
        const auto idx = static_cast<Point2DIdx>(
            fields.Integer("POINT2D_IDX of a track element", 0, kMaxId32));
        Link(colmap_id, id, image_id, idx, reader);
      }
    }
  }

  void Link(uint64_t colmap_point_id, Point3DId point_id, ImageId colmap_image,
            Point2DIdx idx, const LineReader& reader) {
    const std::string element = "track element (" +
                                std::to_string(colmap_image) + ", " +
                                std::to_string(idx) + ")";
    const auto image = image_ids_.find(colmap_image);
    if (image == image_ids_.end()) {
      reader.Fail(element + ": image " + std::to_string(colmap_image) +
                  " is not in images.txt");
    }
    PendingImage& pending = pending_.at(image->second);
    if (idx >= pending.links.size()) {
      reader.Fail(element + ": image " + std::to_string(colmap_image) +
                  " has only " + std::to_string(pending.links.size()) +
                  " 2D points");
    }
    PendingLink& link = pending.links[idx];
    if (!link.has_point || link.colmap_point_id != colmap_point_id) {
      reader.Fail(element + " of 3D point " + std::to_string(colmap_point_id) +
                  ": images.txt gives that 2D point " +
                  (link.has_point
                       ? "3D point " + std::to_string(link.colmap_point_id)
                       : std::string("no 3D point (-1)")));
    }
    if (link.linked) reader.Fail(element + " is listed twice");
    link.linked = true;
    reconstruction_.AddTrackElement(point_id, image->second, idx);
  }

  void CheckEveryLinkUsed() const {
    for (const auto& [image_id, pending] : pending_) {
      for (size_t idx = 0; idx < pending.links.size(); ++idx) {
        const PendingLink& link = pending.links[idx];
        if (link.has_point && !link.linked) {
          throw InputError(PathOf("images.txt") + ":" +
                           std::to_string(pending.line_number) + ": 2D point " +
                           std::to_string(idx) + " refers to 3D point " +
                           std::to_string(link.colmap_point_id) +
                           ", whose track in points3D.txt does not list it");
        }
      }
    }
  }

  std::string dir_;
  Reconstruction reconstruction_;
  std::unordered_map<CameraId, CameraId> camera_ids_;  // COLMAP's -> ours
  std::unordered_map<ImageId, ImageId> image_ids_;     // COLMAP's -> ours
  // By our image id, ordered so that the first problem found is always the
  // same one.
  std::map<ImageId, PendingImage> pending_;
};

}  // namespace

Reconstruction ReadColmapText(const std::string& dir) {
  return ColmapTextReader(dir).Read();
}

std::string FindColmapTextModel(const std::string& dir) {
  namespace fs = std::filesystem;
  std::error_code ec;
  for (const fs::path& candidate : {fs::path(dir), fs::path(dir) / "sparse",
                                    fs::path(dir) / "sparse" / "0"}) {
    if (fs::exists(candidate / "cameras.txt", ec)) return candidate.string();
    if (fs::exists(candidate / "cameras.bin", ec)) {
      throw InputError(candidate.string() +
                       ": holds a binary COLMAP model (cameras.bin); convert "
                       "it with `colmap model_converter --output_type TXT`");
    }
  }
  return "";
}

}  // namespace vantage
