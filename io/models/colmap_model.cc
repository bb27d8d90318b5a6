// The writing half of io/models/colmap_model.h; the reader is
// colmap_model_reader.cc.
#include "io/models/colmap_model.h"

#include <array>
#include <charconv>
#include <cmath>
#include <filesystem>

#include "io/files/output_file.h"
#include "io/models/colmap_model_parts.h"
#include "pipeline/base/error.h"

namespace vantage {
namespace {

using io_internal::ChunkedWriter;
using io_internal::ColmapQuaternion;
using io_internal::IsWritten;
using io_internal::NumWrittenElements;
using io_internal::OutputFile;

// Formats numbers the way COLMAP 3.8's streams do (precision 17, general
// notation, i.e. printf's %.17g) into one output file.
class ColmapFormatter {
 public:
  explicit ColmapFormatter(const std::string& path)
      : path_(path),
        file_(path, OutputFile::Compression::kNone),
        out_(&file_) {}

  ColmapFormatter& Text(std::string_view text) {
    out_.Append(text);
    return *this;
  }
  ColmapFormatter& Integer(int64_t value) {
    const auto result = std::to_chars(buf_, buf_ + sizeof(buf_), value);
    return Text(std::string_view(buf_, result.ptr - buf_));
  }
  ColmapFormatter& Number(double value) {
    if (!std::isfinite(value)) {
      throw InputError(path_ + ": cannot write a non-finite number");
    }
    const auto result = std::to_chars(buf_, buf_ + sizeof(buf_), value,
                                      std::chars_format::general, 17);
    return Text(std::string_view(buf_, result.ptr - buf_));
  }
  void Commit() {
    out_.Flush();
    file_.Commit();
  }

 private:
  std::string path_;
  OutputFile file_;
  ChunkedWriter out_;
  char buf_[64];
};

void WriteCameras(const Reconstruction& reconstruction,
                  const std::string& path) {
  ColmapFormatter out(path);
  out.Text("# Camera list with one line of data per camera:\n")
      .Text("#   CAMERA_ID, MODEL, WIDTH, HEIGHT, PARAMS[]\n")
      .Text("# Number of cameras: ")
      .Integer(reconstruction.cameras().size())
      .Text("\n");
  for (const auto& [camera_id, camera] : reconstruction.cameras()) {
    out.Integer(camera_id)
        .Text(" ")
        .Text(ModelInfo(camera.model).name)
        .Text(" ")
        .Integer(camera.width)
        .Text(" ")
        .Integer(camera.height);
    for (double param : camera.params) out.Text(" ").Number(param);
    out.Text("\n");
  }
  out.Commit();
}

void WriteImages(const Reconstruction& reconstruction,
                 const std::string& path) {
  size_t num_registered = 0, num_observations = 0;
  for (const auto& [image_id, image] : reconstruction.images()) {
    if (!image.registered) continue;
    ++num_registered;
    for (const Observation& obs : image.observations) {
      num_observations += obs.HasPoint3D();
    }
  }
  ColmapFormatter out(path);
  out.Text("# Image list with two lines of data per image:\n")
      .Text(
          "#   IMAGE_ID, QW, QX, QY, QZ, TX, TY, TZ, CAMERA_ID, "
          "NAME\n")
      .Text("#   POINTS2D[] as (X, Y, POINT3D_ID)\n")
      .Text("# Number of images: ")
      .Integer(num_registered)
      .Text(", mean observations per image: ")
      .Number(num_registered ? static_cast<double>(num_observations) /
                                   static_cast<double>(num_registered)
                             : 0.0)
      .Text("\n");
  for (const auto& [image_id, image] : reconstruction.images()) {
    if (!image.registered) continue;
    const std::array<double, 4> q = ColmapQuaternion(image.pose);
    out.Integer(image_id);
    for (double value : q) out.Text(" ").Number(value);
    for (int i = 0; i < 3; ++i) {
      out.Text(" ").Number(image.pose.translation()[i]);
    }
    out.Text(" ").Integer(image.camera_id).Text(" ").Text(image.name);
    out.Text("\n");
    for (size_t i = 0; i < image.observations.size(); ++i) {
      const Observation& obs = image.observations[i];
      if (i > 0) out.Text(" ");
      out.Number(obs.xy.x()).Text(" ").Number(obs.xy.y()).Text(" ");
      if (obs.HasPoint3D()) {
        out.Integer(static_cast<int64_t>(obs.point3d_id));
      } else {
        out.Text("-1");
      }
    }
    out.Text("\n");
  }
  out.Commit();
}

void WritePoints(const Reconstruction& reconstruction,
                 const std::string& path) {
  size_t num_points = 0, num_elements = 0;
  for (const auto& [point_id, point] : reconstruction.points()) {
    const size_t n = NumWrittenElements(reconstruction, point);
    num_points += n > 0;
    num_elements += n;
  }
  ColmapFormatter out(path);
  out.Text("# 3D point list with one line of data per point:\n")
      .Text(
          "#   POINT3D_ID, X, Y, Z, R, G, B, ERROR, "
          "TRACK[] as (IMAGE_ID, POINT2D_IDX)\n")
      .Text("# Number of points: ")
      .Integer(num_points)
      .Text(", mean track length: ")
      .Number(num_points ? static_cast<double>(num_elements) /
                               static_cast<double>(num_points)
                         : 0.0)
      .Text("\n");
  for (const auto& [point_id, point] : reconstruction.points()) {
    // A point seen only by unregistered images would reach COLMAP with an
    // empty track, which it cannot use: leave it out.
    if (NumWrittenElements(reconstruction, point) == 0) continue;
    out.Integer(static_cast<int64_t>(point_id));
    for (int i = 0; i < 3; ++i) out.Text(" ").Number(point.xyz[i]);
    for (int c = 0; c < 3; ++c) out.Text(" ").Integer(point.color[c]);
    out.Text(" ").Number(point.error);
    for (const TrackElement& el : point.track) {
      if (!IsWritten(reconstruction, el.image_id)) continue;
      out.Text(" ").Integer(el.image_id).Text(" ").Integer(el.point2d_idx);
    }
    out.Text("\n");
  }
  out.Commit();
}

}  // namespace

void WriteColmapText(const Reconstruction& reconstruction,
                     const std::string& dir) {
  io_internal::PrepareColmapFolder(reconstruction, dir);
  const std::filesystem::path folder(dir);
  WriteCameras(reconstruction, (folder / "cameras.txt").string());
  WriteImages(reconstruction, (folder / "images.txt").string());
  WritePoints(reconstruction, (folder / "points3D.txt").string());
}

}  // namespace vantage
