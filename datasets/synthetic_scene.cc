// The scene is a street: cameras one `camera_spacing` apart along a gently
// curving path, all looking sideways at a facade-like volume of points. Each
// point is given a window of a few consecutive cameras first and is then
// placed where all of them see it, so tracks stay local (as in a real street
// capture) and generation is linear in the number of points.
#include "datasets/synthetic_scene.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <optional>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace vantage {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Random numbers from std::mt19937, whose output sequence the standard fixes.
// The std:: distributions are implementation-defined (libstdc++ and libc++
// draw different normals from the same engine), so the few we need are
// written out to keep scenes identical everywhere.
class Random {
 public:
  // One independent stream per purpose, so that e.g. changing the noise does
  // not move the points.
  Random(uint32_t seed, uint32_t stream) {
    std::seed_seq seq{seed, stream};
    engine_.seed(seq);
  }

  // Uniform in [0, 1) with 53 random bits.
  double Uniform() {
    const uint64_t hi = engine_() >> 5;
    const uint64_t lo = engine_() >> 6;
    return static_cast<double>((hi << 26) | lo) * 0x1.0p-53;
  }
  double Uniform(double lo, double hi) { return lo + (hi - lo) * Uniform(); }

  // Uniform in [0, n) for n >= 1; rejection avoids the modulo bias.
  uint32_t Index(uint32_t n) {
    const uint64_t range = uint64_t{1} << 32;
    const uint64_t limit = range - range % n;
    uint64_t x;
    do {
      x = engine_();
    } while (x >= limit);
    return static_cast<uint32_t>(x % n);
  }

  // Standard normal by Box-Muller; the second value of each pair is kept.
  double Normal() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    const double radius = std::sqrt(-2 * std::log(1 - Uniform()));
    const double angle = 2 * kPi * Uniform();
    spare_ = radius * std::sin(angle);
    has_spare_ = true;
    return radius * std::cos(angle);
  }

  // Failures before the first success with success probability p in (0, 1].
  int Geometric(double p) {
    if (p >= 1) return 0;
    return static_cast<int>(
        std::floor(std::log(1 - Uniform()) / std::log(1 - p)));
  }

 private:
  std::mt19937 engine_;
  bool has_spare_ = false;
  double spare_ = 0;
};

enum Stream : uint32_t { kGeometry = 1, kNoise, kOutliers, kPerturbation };

constexpr double kCameraHeight = 1.6;        // above the street, world units
constexpr double kRotationJitter = 0.02;     // radians, per angle-axis axis
constexpr double kPositionJitter = 0.02;     // times camera_spacing
constexpr int kMaxPlacementAttempts = 1000;  // windows per point
constexpr int kRaysPerWindow = 10;           // rays tried per window

// The path: a sinusoid in the ground plane (z up) with a wavelength of ~250
// cameras. The slow turn gives the cameras different headings, as along a
// real street, rather than one shared orientation plus jitter.
Eigen::Vector3d StreetPosition(double spacing, int index) {
  const double x = spacing * index;
  return {x, 10 * spacing * std::sin(x / (40 * spacing)), kCameraHeight};
}

Eigen::Vector3d StreetTangent(double spacing, int index) {
  const double x = spacing * index;
  return Eigen::Vector3d(1, 0.25 * std::cos(x / (40 * spacing)), 0)
      .normalized();
}

std::vector<double> ModelParams(const SyntheticSceneOptions& o) {
  const double f = o.focal, cx = o.width / 2.0, cy = o.height / 2.0;
  // Normalised radius of the image corner; k1 alone would move the corner
  // by corner_distortion_px inwards, k2 gives back a fifth of that.
  const double rc = std::hypot(cx, cy) / f;
  const double k1 = -o.corner_distortion_px / (f * std::pow(rc, 3));
  const double k2 = 0.2 * o.corner_distortion_px / (f * std::pow(rc, 5));
  switch (o.model) {
    case CameraModelId::kPinhole:
      return {f, f, cx, cy};
    case CameraModelId::kSimpleRadial:
      return {f, cx, cy, k1};
    case CameraModelId::kRadial:
      return {f, cx, cy, k1, k2};
    case CameraModelId::kBal:
      return {f, k1, k2};
  }
  throw std::invalid_argument("SynthesizeScene: unknown camera model");
}

// The camera looks to the left of the street with x along the direction of
// travel. COLMAP frames have y down and look down +z; BAL frames have y up
// and look down -z.
Eigen::Matrix3d StreetRotation(CameraModelId model,
                               const Eigen::Vector3d& tangent) {
  const Eigen::Vector3d up(0, 0, 1);
  const Eigen::Vector3d left = up.cross(tangent);
  Eigen::Matrix3d rotation;  // rows are the camera axes in world coordinates
  if (LooksDownPositiveZ(model)) {
    rotation << tangent.transpose(), -up.transpose(), left.transpose();
  } else {
    rotation << tangent.transpose(), up.transpose(), -left.transpose();
  }
  return rotation;
}

Pose MakePose(const SyntheticSceneOptions& o, int index, Random& rng) {
  Eigen::Vector3d jitter;
  for (int k = 0; k < 3; ++k) jitter[k] = kRotationJitter * rng.Normal();
  Eigen::Matrix3d rotation =
      StreetRotation(o.model, StreetTangent(o.camera_spacing, index));
  if (jitter.norm() > 0) {
    rotation = Eigen::AngleAxisd(jitter.norm(), jitter.normalized()) * rotation;
  }
  Eigen::Vector3d center = StreetPosition(o.camera_spacing, index);
  for (int k = 0; k < 3; ++k) {
    center[k] += kPositionJitter * o.camera_spacing * rng.Normal();
  }
  return Pose::FromRotationTranslation(rotation, -rotation * center);
}

// COLMAP models put the pixel origin at the top-left corner, BAL (which has
// no principal point) at the image centre.
bool InsideImage(const Camera& camera, const Eigen::Vector2d& pixel) {
  const bool centred = ModelInfo(camera.model).principal_point_indices.empty();
  const double x0 = centred ? -camera.width / 2.0 : 0;
  const double y0 = centred ? -camera.height / 2.0 : 0;
  return pixel.x() > x0 && pixel.x() < x0 + camera.width && pixel.y() > y0 &&
         pixel.y() < y0 + camera.height;
}

std::optional<Eigen::Vector2d> ProjectToImage(const Camera& camera,
                                              const Pose& pose,
                                              const Eigen::Vector3d& xyz) {
  const auto pixel =
      ProjectInFront(camera.model, camera.params.data(), pose.Apply(xyz));
  if (!pixel || !InsideImage(camera, *pixel)) return std::nullopt;
  return pixel;
}

struct PlacedPoint {
  Eigen::Vector3d xyz;
  int first_camera;  // the track is first_camera .. first_camera + length - 1
  int length;
  std::vector<Eigen::Vector2d> pixels;  // one per camera of the track
};

// Draws a track length and a window of consecutive cameras, then points on
// random rays of the window's middle camera until every camera of the window
// sees one. Long windows need far points, so after a few rays the length is
// drawn again; the mean track length ends up a little below the target.
PlacedPoint PlacePoint(const SyntheticSceneOptions& o,
                       const std::vector<Camera>& cameras,
                       const std::vector<Pose>& poses, Random& rng) {
  const int n = o.num_cameras;
  const int max_length = std::min(o.max_observations_per_point, n);
  const double success = 1 / (o.mean_track_length - 1);
  const double half_w = o.width / (2 * o.focal);
  const double half_h = o.height / (2 * o.focal);
  PlacedPoint placed;
  for (int attempt = 0; attempt < kMaxPlacementAttempts; ++attempt) {
    const int length = std::min(max_length, 2 + rng.Geometric(success));
    // The window centre is uniform over a range wider by length/2 at each
    // end and the window is then clamped into the path: every camera, the
    // two end ones included, is in a window with the same probability.
    const double centre = rng.Uniform(-length / 2.0, n - 1 + length / 2.0);
    const int first =
        std::clamp(static_cast<int>(std::lround(centre - (length - 1) / 2.0)),
                   0, n - length);
    const Pose& pose = poses[first + length / 2];
    for (int ray = 0; ray < kRaysPerWindow; ++ray) {
      const double depth = rng.Uniform(o.min_depth, o.max_depth);
      const double u = rng.Uniform(-half_w, half_w);
      const double v = rng.Uniform(-half_h, half_h);
      const double z = LooksDownPositiveZ(o.model) ? depth : -depth;
      placed.xyz =
          pose.Rotation().transpose() *
          (Eigen::Vector3d(u * depth, v * depth, z) - pose.Translation());
      placed.pixels.clear();
      for (int c = first; c < first + length; ++c) {
        auto pixel = ProjectToImage(cameras[c], poses[c], placed.xyz);
        if (!pixel) break;
        placed.pixels.push_back(*pixel);
      }
      if (static_cast<int>(placed.pixels.size()) == length) {
        placed.first_camera = first;
        placed.length = length;
        return placed;
      }
    }
  }
  throw std::runtime_error(
      "SynthesizeScene: no point visible in two cameras; the options passed "
      "Check() but the geometry is degenerate");
}

// A viridis-like ramp over the height range the cameras can see, so that the
// facade reads as horizontal bands in a point-cloud viewer.
std::array<uint8_t, 3> HeightColor(const SyntheticSceneOptions& o, double z) {
  static constexpr double kStops[5][3] = {{68, 1, 84},
                                          {59, 82, 139},
                                          {33, 145, 140},
                                          {94, 201, 98},
                                          {253, 231, 37}};
  const double reach = o.max_depth * o.height / (2 * o.focal);
  const double t =
      std::clamp((z - kCameraHeight + reach) / (2 * reach), 0.0, 1.0) * 4;
  const int i = std::min(static_cast<int>(t), 3);
  const double a = t - i;
  std::array<uint8_t, 3> color;
  for (int k = 0; k < 3; ++k) {
    color[k] = static_cast<uint8_t>(
        std::lround((1 - a) * kStops[i][k] + a * kStops[i + 1][k]));
  }
  return color;
}

Reconstruction MakeTruth(const SyntheticSceneOptions& o) {
  Random rng(o.seed, kGeometry);
  std::vector<Camera> cameras(o.num_cameras);
  std::vector<Pose> poses(o.num_cameras);
  Reconstruction truth;
  for (int i = 0; i < o.num_cameras; ++i) {
    const uint32_t id = static_cast<uint32_t>(i + 1);
    cameras[i] = {id, o.model, o.width, o.height, ModelParams(o)};
    poses[i] = MakePose(o, i, rng);
    truth.AddCamera(cameras[i]);
    Image image;
    image.image_id = id;
    image.camera_id = id;
    image.name = "synthetic_" + std::to_string(id);
    image.pose = poses[i];
    truth.AddImage(std::move(image));
  }
  for (int j = 0; j < o.num_points; ++j) {
    const PlacedPoint placed = PlacePoint(o, cameras, poses, rng);
    Point3D point;
    point.xyz = placed.xyz;
    point.color = HeightColor(o, placed.xyz.z());
    point.error = 0;
    const Point3DId point_id = truth.AddPoint(std::move(point));
    for (int k = 0; k < placed.length; ++k) {
      truth.AddObservation(static_cast<ImageId>(placed.first_camera + k + 1),
                           placed.pixels[k], point_id);
    }
  }
  return truth;
}

// Observations of `initial` in image-id then observation order, the order
// is_outlier uses.
std::vector<Observation*> FlatObservations(Reconstruction& r) {
  std::vector<Observation*> flat;
  flat.reserve(r.NumObservations());
  for (auto& [id, image] : r.mutable_images()) {
    for (Observation& obs : image.observations) flat.push_back(&obs);
  }
  return flat;
}

// Noise is drawn for every observation, outliers or not, so that the inliers
// are the same whatever the outlier fraction.
void AddNoiseAndOutliers(const SyntheticSceneOptions& o, SyntheticScene& s) {
  std::vector<Observation*> flat = FlatObservations(s.initial);
  Random noise(o.seed, kNoise);
  std::vector<Eigen::Vector2d> truth_xy(flat.size());
  for (size_t k = 0; k < flat.size(); ++k) {
    truth_xy[k] = flat[k]->xy;
    flat[k]->xy.x() += o.noise_px * noise.Normal();
    flat[k]->xy.y() += o.noise_px * noise.Normal();
  }

  // Exactly round(fraction * count) outliers, by a partial Fisher-Yates
  // shuffle of the observation indices.
  Random outliers(o.seed, kOutliers);
  const size_t count = flat.size();
  const size_t num_outliers = std::min(
      count, static_cast<size_t>(std::llround(o.outlier_fraction * count)));
  std::vector<uint32_t> order(count);
  for (size_t k = 0; k < count; ++k) order[k] = static_cast<uint32_t>(k);
  s.is_outlier.assign(count, false);
  for (size_t k = 0; k < num_outliers; ++k) {
    const size_t pick = k + outliers.Index(static_cast<uint32_t>(count - k));
    std::swap(order[k], order[pick]);
    s.is_outlier[order[k]] = true;
  }
  // A gross mismatch does not carry the measurement noise: it is the true
  // pixel moved in a random direction by [min, 5 min] pixels.
  for (size_t k = 0; k < count; ++k) {
    if (!s.is_outlier[k]) continue;
    const double angle = outliers.Uniform(0, 2 * kPi);
    const double length =
        outliers.Uniform(o.outlier_min_px, 5 * o.outlier_min_px);
    flat[k]->xy = truth_xy[k] +
                  length * Eigen::Vector2d(std::cos(angle), std::sin(angle));
  }
}

void PerturbPosesAndPoints(const SyntheticSceneOptions& o,
                           Reconstruction& initial) {
  Random rng(o.seed, kPerturbation);
  for (auto& [id, image] : initial.mutable_images()) {
    for (double& p : image.pose.params) p += o.pose_perturbation * rng.Normal();
  }
  for (auto& [id, point] : initial.mutable_points()) {
    for (int k = 0; k < 3; ++k) {
      point.xyz[k] += o.point_perturbation * rng.Normal();
    }
    point.error = -1;
  }
}

}  // namespace

std::string SyntheticSceneOptions::Check() const {
  std::ostringstream why;
  // Written as !(x > y) so that NaN fails as well.
  if (num_cameras < 2) {
    why << "num_cameras must be >= 2 (got " << num_cameras << ")";
  } else if (num_points < 1) {
    why << "num_points must be >= 1 (got " << num_points << ")";
  } else if (std::find(AllCameraModels().begin(), AllCameraModels().end(),
                       model) == AllCameraModels().end()) {
    why << "unknown camera model " << static_cast<int>(model);
  } else if (width < 2 || height < 2) {
    why << "image size must be at least 2x2 (got " << width << "x" << height
        << ")";
  } else if (!(focal > 0) || !std::isfinite(focal)) {
    why << "focal must be > 0 (got " << focal << ")";
  } else if (!(noise_px >= 0) || !std::isfinite(noise_px)) {
    why << "noise_px must be >= 0 (got " << noise_px << ")";
  } else if (!(outlier_fraction >= 0 && outlier_fraction <= 1)) {
    why << "outlier_fraction must be in [0, 1] (got " << outlier_fraction
        << ")";
  } else if (!(outlier_min_px > 0) || !std::isfinite(outlier_min_px)) {
    why << "outlier_min_px must be > 0 (got " << outlier_min_px << ")";
  } else if (max_observations_per_point < 2) {
    why << "max_observations_per_point must be >= 2 (got "
        << max_observations_per_point << ")";
  } else if (!(mean_track_length >= 2 &&
               mean_track_length <= max_observations_per_point)) {
    why << "mean_track_length must be in [2, max_observations_per_point] "
           "(got "
        << mean_track_length << ")";
  } else if (!(camera_spacing > 0) || !std::isfinite(camera_spacing)) {
    why << "camera_spacing must be > 0 (got " << camera_spacing << ")";
  } else if (!(min_depth > 0 && min_depth <= max_depth) ||
             !std::isfinite(max_depth)) {
    why << "depths must satisfy 0 < min_depth <= max_depth (got " << min_depth
        << ", " << max_depth << ")";
  } else if (!(max_depth * width / focal > 2 * camera_spacing)) {
    // Otherwise hardly any point at all is seen by two neighbours.
    why << "the image footprint at max_depth (" << max_depth * width / focal
        << ") must exceed twice camera_spacing (" << camera_spacing << ")";
  } else if (!(corner_distortion_px >= 0 &&
               corner_distortion_px <
                   0.1 * std::hypot(width / 2.0, height / 2.0))) {
    // Beyond this the radial polynomial may fold back inside the image.
    why << "corner_distortion_px must be in [0, 10% of the corner radius) "
           "(got "
        << corner_distortion_px << ")";
  } else if (!(pose_perturbation >= 0) || !std::isfinite(pose_perturbation)) {
    why << "pose_perturbation must be >= 0 (got " << pose_perturbation << ")";
  } else if (!(point_perturbation >= 0) || !std::isfinite(point_perturbation)) {
    why << "point_perturbation must be >= 0 (got " << point_perturbation << ")";
  }
  return why.str();
}

SyntheticScene SynthesizeScene(const SyntheticSceneOptions& options) {
  const std::string problem = options.Check();
  if (!problem.empty()) {
    throw std::invalid_argument("SynthesizeScene: " + problem);
  }
  SyntheticScene scene;
  scene.truth = MakeTruth(options);
  scene.initial = scene.truth;
  AddNoiseAndOutliers(options, scene);
  PerturbPosesAndPoints(options, scene.initial);
  return scene;
}

}  // namespace vantage
