#include "pipeline/stages/cluster_model_store.h"

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <type_traits>

#include "io/files/atomic_write.h"
#include "pipeline/base/error.h"

namespace vantage {
namespace {

namespace fs = std::filesystem;

constexpr char kMagic[] = "vantage cluster result 1\n";
constexpr char kEnd[] = "end\n";

// FNV-1a, 64 bits: a content digest to tell one input from another (not
// a defence against anyone), cheap enough for millions of keypoints.
class Digest {
 public:
  void Bytes(const void* data, size_t n) {
    const auto* p = static_cast<const unsigned char*>(data);
    for (size_t i = 0; i < n; ++i) {
      h_ = (h_ ^ p[i]) * 1099511628211ull;
    }
  }
  template <typename T>
  void Add(const T& v) {
    static_assert(std::is_arithmetic_v<T> || std::is_enum_v<T>);
    Bytes(&v, sizeof v);
  }
  void Add(const std::string& s) {
    Add(s.size());
    Bytes(s.data(), s.size());
  }
  void Add(const Eigen::Matrix3d& m) { Bytes(m.data(), sizeof(double) * 9); }
  uint64_t value() const { return h_; }

 private:
  uint64_t h_ = 14695981039346656037ull;
};

uint64_t DigestOf(const MapperInput& input) {
  Digest d;
  for (const auto& [id, camera] : input.cameras) {
    d.Add(id);
    d.Add(camera.model);
    d.Add(camera.width);
    d.Add(camera.height);
    for (double p : camera.params) d.Add(p);
  }
  for (const auto& [id, known] : input.prior_focal_known) {
    d.Add(id);
    d.Add(known);
  }
  for (const auto& [id, given] : input.calibration_given) {
    d.Add(id);
    d.Add(given);
  }
  for (const MapperImage& image : input.images) {
    d.Add(image.image_id);
    d.Add(image.name);
    d.Add(image.camera_id);
    d.Add(image.keypoints.size());
    for (const Keypoint& k : image.keypoints) {
      d.Add(k.x);
      d.Add(k.y);
      d.Add(k.scale);
      d.Add(k.orientation);
      d.Bytes(k.color.data(), 3);
    }
  }
  for (const MapperPair& pair : input.pairs) {
    const TwoViewGeometry& g = pair.geometry;
    d.Add(pair.image_id1);
    d.Add(pair.image_id2);
    d.Add(g.type);
    d.Add(g.inlier_matches.size());
    for (const FeatureMatch& m : g.inlier_matches) {
      d.Add(m.idx1);
      d.Add(m.idx2);
    }
    d.Add(g.E);
    d.Add(g.F);
    d.Add(g.H);
    d.Add(g.R);
    d.Bytes(g.t.data(), sizeof(double) * 3);
    d.Add(g.has_relative_pose);
    d.Add(g.num_inliers_E);
    d.Add(g.num_inliers_F);
    d.Add(g.num_inliers_H);
    d.Add(g.triangulation_angle_deg);
    d.Add(g.rotation_std_px);
    d.Add(g.rejection);
    d.Add(g.risks);
  }
  return d.value();
}

// Little-endian machines only (x86-64, aarch64): the file is read by the
// same program on the same kind of node that wrote it.
class Writer {
 public:
  template <typename T>
  void Put(const T& v) {
    static_assert(std::is_arithmetic_v<T> || std::is_enum_v<T>);
    out_.append(reinterpret_cast<const char*>(&v), sizeof v);
  }
  void Put(const std::string& s) {
    Put(static_cast<uint64_t>(s.size()));
    out_ += s;
  }
  void Raw(const char* s) { out_ += s; }
  const std::string& bytes() const { return out_; }

 private:
  std::string out_;
};

class Reader {
 public:
  Reader(std::string bytes, std::string path)
      : in_(std::move(bytes)), path_(std::move(path)) {}
  template <typename T>
  T Get() {
    static_assert(std::is_arithmetic_v<T> || std::is_enum_v<T>);
    T v;
    Need(sizeof v);
    std::memcpy(&v, in_.data() + at_, sizeof v);
    at_ += sizeof v;
    return v;
  }
  std::string GetString() {
    const uint64_t n = Get<uint64_t>();
    Need(n);
    std::string s = in_.substr(at_, n);
    at_ += n;
    return s;
  }
  // A count of items of at least `item_bytes` each: refused when the rest
  // of the file could not hold them, before anything is allocated.
  uint64_t GetCount(size_t item_bytes) {
    const uint64_t n = Get<uint64_t>();
    if (item_bytes > 0 && n > (in_.size() - at_) / item_bytes) Fail();
    return n;
  }
  void Expect(const char* text) {
    const size_t n = std::strlen(text);
    Need(n);
    if (in_.compare(at_, n, text) != 0) Fail();
    at_ += n;
  }
  bool AtEnd() const { return at_ == in_.size(); }
  [[noreturn]] void Fail() const {
    throw InputError(path_ +
                     ": not a cluster result of this version (damaged or "
                     "truncated at byte " +
                     std::to_string(at_) +
                     "); delete it and the cluster is mapped again");
  }

 private:
  void Need(size_t n) const {
    if (n > in_.size() - at_) Fail();
  }
  std::string in_;
  std::string path_;
  size_t at_ = 0;
};

void PutReconstruction(const Reconstruction& rec, Writer* w) {
  w->Put(static_cast<uint64_t>(rec.cameras().size()));
  for (const auto& [id, c] : rec.cameras()) {
    w->Put(id);
    w->Put(c.model);
    w->Put(c.width);
    w->Put(c.height);
    w->Put(static_cast<uint64_t>(c.params.size()));
    for (double p : c.params) w->Put(p);
  }
  w->Put(static_cast<uint64_t>(rec.images().size()));
  for (const auto& [id, image] : rec.images()) {
    w->Put(id);
    w->Put(image.name);
    w->Put(image.camera_id);
    for (double p : image.pose.params) w->Put(p);
    w->Put(static_cast<uint8_t>(image.registered));
    w->Put(static_cast<uint64_t>(image.observations.size()));
    for (const Observation& o : image.observations) {
      w->Put(o.xy.x());
      w->Put(o.xy.y());
    }
  }
  w->Put(static_cast<uint64_t>(rec.points().size()));
  for (const auto& [id, point] : rec.points()) {
    w->Put(id);
    for (int i = 0; i < 3; ++i) w->Put(point.xyz[i]);
    for (uint8_t c : point.color) w->Put(c);
    w->Put(point.error);
    // The track in its order: the links are made again in this order, so
    // each image's observations and each point's track read back as they
    // were.
    w->Put(static_cast<uint64_t>(point.track.size()));
    for (const TrackElement& t : point.track) {
      w->Put(t.image_id);
      w->Put(t.point2d_idx);
    }
  }
  w->Put(rec.next_point_id());
}

Reconstruction GetReconstruction(Reader* r) {
  Reconstruction rec;
  for (uint64_t n = r->GetCount(20); n > 0; --n) {
    Camera c;
    c.camera_id = r->Get<CameraId>();
    c.model = r->Get<CameraModelId>();
    c.width = r->Get<int>();
    c.height = r->Get<int>();
    c.params.resize(r->GetCount(8));
    for (double& p : c.params) p = r->Get<double>();
    const CameraId id = c.camera_id;
    if (rec.AddCamera(std::move(c)) != id) r->Fail();
  }
  for (uint64_t n = r->GetCount(20); n > 0; --n) {
    Image image;
    image.image_id = r->Get<ImageId>();
    image.name = r->GetString();
    image.camera_id = r->Get<CameraId>();
    for (double& p : image.pose.params) p = r->Get<double>();
    image.registered = r->Get<uint8_t>() != 0;
    image.observations.resize(r->GetCount(16));
    for (Observation& o : image.observations) {
      o.xy.x() = r->Get<double>();
      o.xy.y() = r->Get<double>();
    }
    if (!rec.cameras().count(image.camera_id)) r->Fail();
    const ImageId id = image.image_id;
    if (rec.AddImage(std::move(image)) != id) r->Fail();
  }
  for (uint64_t n = r->GetCount(40); n > 0; --n) {
    const Point3DId id = r->Get<Point3DId>();
    Point3D point;
    for (int i = 0; i < 3; ++i) point.xyz[i] = r->Get<double>();
    for (uint8_t& c : point.color) c = r->Get<uint8_t>();
    point.error = r->Get<double>();
    if (id < rec.next_point_id()) r->Fail();
    rec.AddPointWithId(id, point);
    for (uint64_t k = r->GetCount(8); k > 0; --k) {
      const ImageId image = r->Get<ImageId>();
      const Point2DIdx idx = r->Get<Point2DIdx>();
      auto it = rec.images().find(image);
      if (it == rec.images().end() || idx >= it->second.observations.size() ||
          it->second.observations[idx].HasPoint3D()) {
        r->Fail();
      }
      rec.AddTrackElement(id, image, idx);
    }
  }
  const Point3DId next = r->Get<Point3DId>();
  if (next < rec.next_point_id()) r->Fail();
  rec.set_next_point_id(next);
  return rec;
}

// What the report reads of a model's last adjustment; not its iteration
// record (steps, cost trace), which only bench-ba prints.
void PutAdjustment(const BundleAdjustmentSummary& s, Writer* w) {
  w->Put(s.iterations);
  w->Put(s.successful_iterations);
  w->Put(s.initial_cost);
  w->Put(s.final_cost);
  w->Put(s.initial_rms_px);
  w->Put(s.final_rms_px);
  w->Put(s.termination);
  w->Put(s.linear_solver);
  w->Put(static_cast<uint8_t>(s.usable));
  w->Put(s.total_seconds);
  w->Put(s.setup_seconds);
  w->Put(s.covariance_seconds);
  w->Put(s.num_residuals);
  w->Put(s.num_parameters);
  w->Put(s.num_cameras);
  w->Put(s.num_points);
  w->Put(s.sigma2);
  w->Put(s.backend);
  w->Put(static_cast<uint64_t>(s.uncertainty.size()));
  for (const auto& [id, u] : s.uncertainty) {
    w->Put(id);
    w->Put(u.position_std);
    w->Put(u.rotation_std_deg);
    for (int i = 0; i < 3; ++i) w->Put(u.position_axis_std[i]);
    for (int i = 0; i < 36; ++i) w->Put(u.pose_covariance.data()[i]);
  }
  w->Put(static_cast<uint64_t>(s.diagnosis.size()));
  for (const BaSymptom& d : s.diagnosis) {
    w->Put(d.name);
    w->Put(static_cast<uint8_t>(d.present));
    w->Put(d.value);
    w->Put(d.threshold);
    w->Put(d.measured);
    w->Put(d.cause);
    w->Put(d.fix);
  }
}

BundleAdjustmentSummary GetAdjustment(Reader* r) {
  BundleAdjustmentSummary s;
  s.iterations = r->Get<int>();
  s.successful_iterations = r->Get<int>();
  s.initial_cost = r->Get<double>();
  s.final_cost = r->Get<double>();
  s.initial_rms_px = r->Get<double>();
  s.final_rms_px = r->Get<double>();
  s.termination = r->GetString();
  s.linear_solver = r->GetString();
  s.usable = r->Get<uint8_t>() != 0;
  s.total_seconds = r->Get<double>();
  s.setup_seconds = r->Get<double>();
  s.covariance_seconds = r->Get<double>();
  s.num_residuals = r->Get<int>();
  s.num_parameters = r->Get<int>();
  s.num_cameras = r->Get<int>();
  s.num_points = r->Get<int>();
  s.sigma2 = r->Get<double>();
  s.backend = r->GetString();
  for (uint64_t n = r->GetCount(4 + 8 * 41); n > 0; --n) {
    const ImageId id = r->Get<ImageId>();
    PoseUncertainty u;
    u.position_std = r->Get<double>();
    u.rotation_std_deg = r->Get<double>();
    for (int i = 0; i < 3; ++i) u.position_axis_std[i] = r->Get<double>();
    for (int i = 0; i < 36; ++i) u.pose_covariance.data()[i] = r->Get<double>();
    s.uncertainty[id] = u;
  }
  for (uint64_t n = r->GetCount(8 * 6); n > 0; --n) {
    BaSymptom d;
    d.name = r->GetString();
    d.present = r->Get<uint8_t>() != 0;
    d.value = r->Get<double>();
    d.threshold = r->Get<double>();
    d.measured = r->GetString();
    d.cause = r->GetString();
    d.fix = r->GetString();
    s.diagnosis.push_back(std::move(d));
  }
  return s;
}

std::string Hex(uint64_t v) {
  char text[17];
  std::snprintf(text, sizeof text, "%016llx",
                static_cast<unsigned long long>(v));
  return text;
}

uint64_t ClusterKey(uint64_t input_digest,
                    const std::vector<ImageId>& cluster) {
  Digest d;
  d.Add(input_digest);
  d.Add(cluster.size());
  for (ImageId id : cluster) d.Add(id);
  return d.value();
}

}  // namespace

ClusterModelStore::ClusterModelStore(const std::string& workspace,
                                     const MapperInput& input,
                                     const std::string& mapper_options)
    : folder_((fs::path(workspace) / "clusters").string()) {
  Digest d;
  d.Add(DigestOf(input));
  d.Add(mapper_options);
  input_digest_ = d.value();
}

std::string ClusterModelStore::PathFor(
    const std::vector<ImageId>& cluster) const {
  return (fs::path(folder_) /
          ("cluster-" + Hex(ClusterKey(input_digest_, cluster)) + ".bin"))
      .string();
}

std::optional<MapperResult> ClusterModelStore::Find(
    const std::vector<ImageId>& cluster) const {
  const std::string path = PathFor(cluster);
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::nullopt;
  std::ostringstream bytes;
  bytes << in.rdbuf();
  Reader r(bytes.str(), path);
  r.Expect(kMagic);
  if (r.Get<uint64_t>() != ClusterKey(input_digest_, cluster)) r.Fail();
  MapperResult result;
  for (uint64_t n = r.GetCount(8); n > 0; --n) {
    MapperModel m;
    m.reconstruction = GetReconstruction(&r);
    m.registration_order.resize(r.GetCount(4));
    for (ImageId& id : m.registration_order) id = r.Get<ImageId>();
    m.final_ba = GetAdjustment(&r);
    m.origin = r.GetString();
    m.init_relaxation = r.Get<int>();
    m.relaxed_registrations = r.Get<int>();
    for (uint64_t k = r.GetCount(8); k > 0; --k) {
      m.merges.push_back(r.GetString());
    }
    result.models.push_back(std::move(m));
  }
  for (uint64_t n = r.GetCount(12); n > 0; --n) {
    const ImageId id = r.Get<ImageId>();
    result.unregistered[id] = r.GetString();
  }
  result.num_tracks = r.Get<uint64_t>();
  result.num_conflicting_matches = r.Get<uint64_t>();
  r.Expect(kEnd);
  if (!r.AtEnd()) r.Fail();
  return result;
}

void ClusterModelStore::Keep(const std::vector<ImageId>& cluster,
                             const MapperResult& result) const {
  Writer w;
  w.Raw(kMagic);
  w.Put(ClusterKey(input_digest_, cluster));
  w.Put(static_cast<uint64_t>(result.models.size()));
  for (const MapperModel& m : result.models) {
    PutReconstruction(m.reconstruction, &w);
    w.Put(static_cast<uint64_t>(m.registration_order.size()));
    for (ImageId id : m.registration_order) w.Put(id);
    PutAdjustment(m.final_ba, &w);
    w.Put(m.origin);
    w.Put(m.init_relaxation);
    w.Put(m.relaxed_registrations);
    w.Put(static_cast<uint64_t>(m.merges.size()));
    for (const std::string& text : m.merges) w.Put(text);
  }
  w.Put(static_cast<uint64_t>(result.unregistered.size()));
  for (const auto& [id, why] : result.unregistered) {
    w.Put(id);
    w.Put(why);
  }
  w.Put(static_cast<uint64_t>(result.num_tracks));
  w.Put(static_cast<uint64_t>(result.num_conflicting_matches));
  w.Raw(kEnd);
  std::error_code error;
  fs::create_directories(folder_, error);
  WriteFileAtomically(PathFor(cluster), w.bytes());
}

}  // namespace vantage
