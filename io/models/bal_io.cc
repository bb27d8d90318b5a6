#include "io/models/bal_io.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "io/files/output_file.h"
#include "io/files/quote.h"
#include "io/files/text_reader.h"
#include "pipeline/base/error.h"

namespace vantage {
namespace {

using io_internal::ChunkedWriter;
using io_internal::OutputFile;
using io_internal::QuoteForMessage;
using io_internal::TokenReader;

constexpr int kCameraBlock = 9;  // angle-axis (3), t (3), f, k1, k2
constexpr int kPointBlock = 3;
// Ids and per-image observation indices are 32-bit; a header beyond that is
// garbage, not a large problem.
constexpr int64_t kMaxCount = INT32_MAX;
// Reserve no more than this up front: a lying header must not be able to
// allocate gigabytes before the body proves it is there.
constexpr int64_t kMaxReserve = int64_t{1} << 22;

struct BalObservation {
  uint32_t camera;
  uint32_t point;
  double x;
  double y;
};

class BalParser {
 public:
  explicit BalParser(const std::string& path) : in_(path) {}

  Reconstruction Parse() {
    ReadHeader();
    ReadObservations();
    ReadNumbers(num_cameras_ * kCameraBlock, &camera_values_, [&](int64_t n) {
      return "expected " + std::to_string(num_cameras_ * kCameraBlock) +
             " camera parameters (" + std::to_string(num_cameras_) +
             " cameras x 9), read " + std::to_string(n);
    });
    ReadNumbers(num_points_ * kPointBlock, &point_values_, [&](int64_t n) {
      return "expected " + std::to_string(num_points_) + " points (" +
             std::to_string(num_points_ * kPointBlock) +
             " coordinates), read " + std::to_string(n) + " coordinates";
    });
    std::string_view token;
    if (NextOnNewLine(&token)) {
      Fail(in_.line(),
           "extra data after the last point: " + QuoteForMessage(token) +
               " (the header declares " + Counts() + ")");
    }
    return Build();
  }

 private:
  [[noreturn]] void Fail(int64_t line, const std::string& problem) const {
    throw InputError(in_.path() + ":" + std::to_string(line) + ": " + problem);
  }

  std::string Counts() const {
    return std::to_string(num_cameras_) + " cameras, " +
           std::to_string(num_points_) + " points, " +
           std::to_string(num_observations_) + " observations";
  }

  // The next token, which must not share the line of the last header or
  // observation line: those lines have a fixed number of fields.
  bool NextOnNewLine(std::string_view* token) {
    if (!in_.Next(token)) return false;
    if (in_.line() == fixed_line_) {
      Fail(fixed_line_, "extra number " + QuoteForMessage(*token) +
                            " at the end of " + fixed_line_kind_);
    }
    return true;
  }

  // Reads up to `count` fields of one fixed-layout line into `fields` and
  // returns how many that line holds (0 at the end of the file). A line
  // with fewer fields is an error unless the file ends on it (`*at_eof`).
  // Fields are copied: a token view dies with the reader's next refill.
  int ReadLine(int count, const char* kind, std::string* fields, bool* at_eof) {
    *at_eof = true;
    std::string_view token;
    if (!NextOnNewLine(&token)) return 0;
    fields[0].assign(token);
    const int64_t line = in_.line();
    record_line_ = line;
    for (int i = 1; i < count; ++i) {
      if (!in_.Next(&token)) return i;
      if (in_.line() != line) {
        *at_eof = false;
        return i;
      }
      fields[i].assign(token);
    }
    *at_eof = false;
    fixed_line_ = line;
    fixed_line_kind_ = kind;
    return count;
  }

  [[noreturn]] void FailShortLine(int64_t line, int found, int expected,
                                  const std::string& what) const {
    Fail(line, what + " has " + std::to_string(found) +
                   (found == 1 ? " number" : " numbers") + ", expected " +
                   std::to_string(expected));
  }

  int64_t ParseInteger(std::string_view token, const char* what) const {
    int64_t value = 0;
    const char* end = token.data() + token.size();
    const auto [ptr, ec] = std::from_chars(token.data(), end, value);
    if (ec == std::errc::result_out_of_range) {
      Fail(in_.line(), std::string(what) + " " + QuoteForMessage(token) +
                           " is out of range");
    }
    if (ec != std::errc() || ptr != end) {
      Fail(in_.line(), std::string("expected an integer ") + what + ", got " +
                           QuoteForMessage(token));
    }
    return value;
  }

  double ParseDouble(std::string_view token) const {
    // from_chars rejects the leading '+' that some writers emit.
    std::string_view digits = token;
    if (digits.size() > 1 && digits[0] == '+' && digits[1] != '-') {
      digits.remove_prefix(1);
    }
    double value = 0;
    const char* end = digits.data() + digits.size();
    const auto [ptr, ec] = std::from_chars(digits.data(), end, value);
    if (ec == std::errc::result_out_of_range && ptr == end) {
      Fail(in_.line(), "number out of double range " + QuoteForMessage(token));
    }
    if (ec != std::errc() || ptr != end) {
      Fail(in_.line(), "expected a number, got " + QuoteForMessage(token));
    }
    if (!std::isfinite(value)) {
      Fail(in_.line(), "non-finite value " + QuoteForMessage(token));
    }
    return value;
  }

  int64_t ParseCount(std::string_view token, const char* what) const {
    const int64_t value = ParseInteger(token, what);
    if (value < 0) {
      Fail(in_.line(), "negative " + std::string(what) + " " +
                           std::to_string(value) + " in the header");
    }
    if (value > kMaxCount) {
      Fail(in_.line(), "absurd " + std::string(what) + " " +
                           std::to_string(value) + " in the header (limit " +
                           std::to_string(kMaxCount) + ")");
    }
    return value;
  }

  void ReadHeader() {
    std::string fields[3];
    bool at_eof = false;
    const int n = ReadLine(3, "the header line", fields, &at_eof);
    if (n == 0) Fail(1, "empty file");
    if (n < 3) {
      FailShortLine(record_line_, n, 3,
                    "the header line (num_cameras num_points "
                    "num_observations)");
    }
    num_cameras_ = ParseCount(fields[0], "number of cameras");
    num_points_ = ParseCount(fields[1], "number of points");
    num_observations_ = ParseCount(fields[2], "number of observations");
  }

  void ReadObservations() {
    observations_.reserve(std::min(num_observations_, kMaxReserve));
    std::string fields[4];
    for (int64_t k = 0; k < num_observations_; ++k) {
      bool at_eof = false;
      const int n = ReadLine(4, "an observation line", fields, &at_eof);
      if (n < 4 && at_eof) {
        Fail(in_.line(), "unexpected end of file: expected " +
                             std::to_string(num_observations_) +
                             " observations, read " + std::to_string(k));
      }
      if (n < 4) {
        // Often the header promises more observations than there are and
        // this is the first camera parameter.
        FailShortLine(record_line_, n, 4,
                      "observation " + std::to_string(k + 1) + " of " +
                          std::to_string(num_observations_) +
                          " (camera_index point_index x y)");
      }
      const int64_t camera = ParseInteger(fields[0], "camera index");
      if (camera < 0 || camera >= num_cameras_) {
        Fail(in_.line(), "camera index " + std::to_string(camera) +
                             " out of range: the header declares " +
                             std::to_string(num_cameras_) + " cameras");
      }
      const int64_t point = ParseInteger(fields[1], "point index");
      if (point < 0 || point >= num_points_) {
        Fail(in_.line(), "point index " + std::to_string(point) +
                             " out of range: the header declares " +
                             std::to_string(num_points_) + " points");
      }
      observations_.push_back({static_cast<uint32_t>(camera),
                               static_cast<uint32_t>(point),
                               ParseDouble(fields[2]), ParseDouble(fields[3])});
    }
  }

  // Reads `count` numbers in any layout (writers differ: one per line, or a
  // camera per line). `eof_problem(n)` describes a body that ends after n.
  template <typename EofProblem>
  void ReadNumbers(int64_t count, std::vector<double>* values,
                   EofProblem eof_problem) {
    values->reserve(std::min(count, kMaxReserve));
    std::string_view token;
    for (int64_t n = 0; n < count; ++n) {
      if (!NextOnNewLine(&token)) {
        Fail(in_.line(), "unexpected end of file: " + eof_problem(n));
      }
      values->push_back(ParseDouble(token));
    }
  }

  Reconstruction Build() const {
    Reconstruction reconstruction;
    std::vector<size_t> observations_per_camera(num_cameras_, 0);
    for (const BalObservation& obs : observations_) {
      ++observations_per_camera[obs.camera];
    }
    for (int64_t i = 0; i < num_cameras_; ++i) {
      const double* block = camera_values_.data() + i * kCameraBlock;
      Camera camera;
      camera.camera_id = static_cast<CameraId>(i + 1);
      camera.model = CameraModelId::kBal;
      camera.params.assign(block + 6, block + 9);
      reconstruction.AddCamera(std::move(camera));

      Image image;
      image.image_id = static_cast<ImageId>(i + 1);
      image.camera_id = static_cast<CameraId>(i + 1);
      image.name = "camera_" + std::to_string(i);
      std::copy(block, block + 6, image.pose.params.begin());
      reconstruction.AddImage(std::move(image));
      reconstruction.mutable_images()
          .at(static_cast<ImageId>(i + 1))
          .observations.reserve(observations_per_camera[i]);
    }
    for (int64_t j = 0; j < num_points_; ++j) {
      const double* xyz = point_values_.data() + j * kPointBlock;
      Point3D point;
      point.xyz = Eigen::Vector3d(xyz[0], xyz[1], xyz[2]);
      reconstruction.AddPoint(std::move(point));  // ids 1, 2, ... in order
    }
    for (const BalObservation& obs : observations_) {
      reconstruction.AddObservation(static_cast<ImageId>(obs.camera + 1),
                                    Eigen::Vector2d(obs.x, obs.y),
                                    static_cast<Point3DId>(obs.point) + 1);
    }
    return reconstruction;
  }

  TokenReader in_;
  int64_t num_cameras_ = 0;
  int64_t num_points_ = 0;
  int64_t num_observations_ = 0;
  int64_t record_line_ = 0;  // line of the fixed-layout line being read
  int64_t fixed_line_ = 0;   // the last complete header or observation line
  const char* fixed_line_kind_ = "";
  std::vector<BalObservation> observations_;
  std::vector<double> camera_values_;
  std::vector<double> point_values_;
};

// --- Writing -----------------------------------------------------------

[[noreturn]] void FailWrite(const std::string& path,
                            const std::string& problem) {
  throw InputError(path + ": cannot write BAL: " + problem);
}

// Checks that the reconstruction is expressible in BAL: one BAL camera per
// image and observations of existing points. Non-finite numbers are caught
// while formatting, which then abandons the temporary file.
void CheckWritable(const Reconstruction& reconstruction,
                   const std::string& path) {
  std::unordered_map<CameraId, ImageId> image_of_camera;
  for (const auto& [image_id, image] : reconstruction.images()) {
    const auto camera = reconstruction.cameras().find(image.camera_id);
    if (camera == reconstruction.cameras().end()) {
      FailWrite(path, "image " + std::to_string(image_id) +
                          " refers to missing camera " +
                          std::to_string(image.camera_id));
    }
    if (camera->second.model != CameraModelId::kBal ||
        camera->second.params.size() != 3) {
      FailWrite(path, "camera " + std::to_string(image.camera_id) +
                          " has model " + ModelInfo(camera->second.model).name +
                          "; BAL stores only BAL cameras (f, k1, k2)");
    }
    const auto [it, inserted] =
        image_of_camera.emplace(image.camera_id, image_id);
    if (!inserted) {
      FailWrite(path, "camera " + std::to_string(image.camera_id) +
                          " is shared by images " + std::to_string(it->second) +
                          " and " + std::to_string(image_id) +
                          "; BAL needs one camera per image");
    }
    for (const Observation& obs : image.observations) {
      if (!obs.HasPoint3D()) continue;  // a feature with no 3D point
      if (!reconstruction.points().count(obs.point3d_id)) {
        FailWrite(path, "image " + std::to_string(image_id) +
                            " observes missing point " +
                            std::to_string(obs.point3d_id));
      }
    }
  }
  for (const auto& [camera_id, camera] : reconstruction.cameras()) {
    if (!image_of_camera.count(camera_id)) {
      FailWrite(path, "camera " + std::to_string(camera_id) +
                          " has no image; BAL needs one camera per image");
    }
  }
}

class BalFormatter {
 public:
  BalFormatter(ChunkedWriter* out, const std::string& path)
      : out_(out), path_(path) {}

  void Integer(uint64_t value) { Append(std::to_chars(buf_, End(), value)); }

  // Shortest text that parses back to the same double.
  void Number(double value) {
    if (!std::isfinite(value)) FailWrite(path_, "non-finite value");
    Append(std::to_chars(buf_, End(), value));
  }

  void Text(std::string_view text) { out_->Append(text); }

 private:
  char* End() { return buf_ + sizeof(buf_); }
  void Append(std::to_chars_result result) {
    out_->Append(std::string_view(buf_, result.ptr - buf_));
  }

  ChunkedWriter* out_;
  const std::string& path_;
  char buf_[64];
};

bool EndsWith(const std::string& s, std::string_view suffix) {
  return s.size() >= suffix.size() &&
         s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

}  // namespace

Reconstruction ReadBal(const std::string& path) {
  return BalParser(path).Parse();
}

void WriteBal(const Reconstruction& reconstruction, const std::string& path) {
  CheckWritable(reconstruction, path);

  std::unordered_map<Point3DId, uint64_t> point_index;
  point_index.reserve(reconstruction.points().size());
  for (const auto& [point_id, point] : reconstruction.points()) {
    point_index.emplace(point_id, point_index.size());
  }

  OutputFile file(path, EndsWith(path, ".bz2")
                            ? OutputFile::Compression::kBzip2
                            : OutputFile::Compression::kNone);
  ChunkedWriter writer(&file);
  BalFormatter out(&writer, path);

  out.Integer(reconstruction.images().size());
  out.Text(" ");
  out.Integer(reconstruction.points().size());
  out.Text(" ");
  out.Integer(reconstruction.NumObservations());
  out.Text("\n");

  uint64_t camera_index = 0;
  for (const auto& [image_id, image] : reconstruction.images()) {
    for (const Observation& obs : image.observations) {
      if (!obs.HasPoint3D()) continue;
      out.Integer(camera_index);
      out.Text(" ");
      out.Integer(point_index.at(obs.point3d_id));
      out.Text(" ");
      out.Number(obs.xy.x());
      out.Text(" ");
      out.Number(obs.xy.y());
      out.Text("\n");
    }
    ++camera_index;
  }
  for (const auto& [image_id, image] : reconstruction.images()) {
    for (double value : image.pose.params) {
      out.Number(value);
      out.Text("\n");
    }
    for (double value : reconstruction.camera(image.camera_id).params) {
      out.Number(value);
      out.Text("\n");
    }
  }
  for (const auto& [point_id, point] : reconstruction.points()) {
    for (int i = 0; i < 3; ++i) {
      out.Number(point.xyz[i]);
      out.Text("\n");
    }
  }
  writer.Flush();
  file.Commit();
}

}  // namespace vantage
