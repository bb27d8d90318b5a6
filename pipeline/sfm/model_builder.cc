#include "pipeline/sfm/model_builder.h"

#include <opencv2/calib3d.hpp>

#include <Eigen/Eigenvalues>
#include <cstdio>

#include <algorithm>
#include <cmath>
#include <map>

#include "pipeline/base/parallel_for.h"
#include "pipeline/sfm/camera_plausibility.h"

namespace vantage::internal {

namespace {

// Occupancy of a coarse-to-fine grid over the image: well-spread
// correspondences constrain a pose better than the same number in a clump.
double VisibilityScore(const std::vector<Eigen::Vector2d>& pixels, int width,
                       int height) {
  double score = 0;
  for (int level = 1; level <= 3; ++level) {
    const int cells = 1 << (level + 1);
    std::set<int> occupied;
    for (const Eigen::Vector2d& p : pixels) {
      const int cx =
          std::clamp(static_cast<int>(p.x() / width * cells), 0, cells - 1);
      const int cy =
          std::clamp(static_cast<int>(p.y() / height * cells), 0, cells - 1);
      occupied.insert(cy * cells + cx);
    }
    score += occupied.size() * static_cast<double>(1 << level);
  }
  return score;
}

// Standard deviation of the pixels along their narrowest direction: the
// square root of the smaller eigenvalue of their 2x2 covariance.
double NarrowestSpread(const std::vector<Eigen::Vector2d>& pixels) {
  if (pixels.size() < 2) return 0;
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const Eigen::Vector2d& p : pixels) mean += p;
  mean /= pixels.size();
  Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
  for (const Eigen::Vector2d& p : pixels) {
    cov += (p - mean) * (p - mean).transpose();
  }
  cov /= pixels.size();
  const double smallest =
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(cov).eigenvalues()[0];
  return std::sqrt(std::max(0.0, smallest));
}

double MeanFocal(const Camera& camera) {
  return MeanFocalLength(camera.model, camera.params.data());
}

}  // namespace

std::vector<InitialPairLevel> InitialPairLevels(const MapperOptions& o) {
  std::vector<InitialPairLevel> levels;
  int inliers = o.init_min_inliers;
  double angle = o.init_min_angle_deg;
  levels.push_back({inliers, angle, false});
  for (int k = 0; k < o.init_relaxations; ++k) {
    inliers = std::max(o.init_min_inliers_floor, inliers / 2);
    angle = std::max(o.init_min_angle_floor_deg, angle / 2);
    // The first relaxation admits the risky pairs at the strict values.
    if (k == 0) {
      levels.push_back({o.init_min_inliers, o.init_min_angle_deg, true});
    }
    levels.push_back({inliers, angle, true});
  }
  return levels;
}

ModelBuilder::ModelBuilder(const MapperInput& input, const TrackSet& tracks,
                           const std::set<ImageId>& images,
                           const MapperOptions& options,
                           const std::map<CameraId, Camera>* cameras)
    : input_(input),
      tracks_(tracks),
      options_(options),
      allowed_(images),
      track_point_(tracks.tracks.size(), kNoPoint3D) {
  for (const auto& [id, camera] : cameras ? *cameras : input.cameras) {
    rec_.AddCamera(camera);
  }
  for (const MapperImage& mi : input.images) {
    if (!allowed_.count(mi.image_id)) continue;
    input_image_[mi.image_id] = &mi;
    Image image;
    image.image_id = mi.image_id;
    image.name = mi.name;
    image.camera_id = mi.camera_id;
    image.registered = false;
    image.observations.reserve(mi.keypoints.size());
    for (const Keypoint& k : mi.keypoints) {
      image.observations.push_back({Eigen::Vector2d(k.x, k.y), kNoPoint3D});
    }
    rec_.AddImage(std::move(image));
  }
  for (TrackId t = 0; t < tracks.tracks.size(); ++t) {
    for (const TrackElement& el : tracks.tracks[t]) {
      if (allowed_.count(el.image_id)) {
        image_tracks_[el.image_id].emplace_back(el.point2d_idx, t);
      }
    }
  }
  for (auto& [id, features] : image_tracks_) {
    std::sort(features.begin(), features.end());
  }
  for (const MapperPair& pair : input.pairs) {
    if (!allowed_.count(pair.image_id1) || !allowed_.count(pair.image_id2)) {
      continue;
    }
    const double w = PairWeight(pair);
    links_[pair.image_id1].emplace_back(pair.image_id2, w);
    links_[pair.image_id2].emplace_back(pair.image_id1, w);
  }
}

double ModelBuilder::PairWeight(const MapperPair& pair) const {
  double w = 1;
  for (uint32_t risk : {kRiskUncertainPose, kRiskWideViewpoint, kRiskChained}) {
    if (pair.geometry.risks & risk) w *= options_.risky_pair_weight;
  }
  return w;
}

bool ModelBuilder::Initialize(const InitialPairLevel& level,
                              std::string* why_not, std::string* how) {
  std::vector<std::pair<double, const MapperPair*>> candidates;
  for (const MapperPair& pair : input_.pairs) {
    const auto type = pair.geometry.type;
    if (!allowed_.count(pair.image_id1) || !allowed_.count(pair.image_id2)) {
      continue;
    }
    if (type != TwoViewGeometryType::kCalibrated &&
        type != TwoViewGeometryType::kUncalibrated) {
      continue;  // planar, panoramic or degenerate: no stable baseline
    }
    const double weight = PairWeight(pair);
    if (weight < 1 && !level.allow_risky) continue;
    const int inliers = static_cast<int>(pair.geometry.inlier_matches.size());
    if (inliers < level.min_inliers) continue;
    candidates.emplace_back(inliers * weight, &pair);
  }
  // Best first; ties in pair order, so the choice is deterministic.
  std::stable_sort(
      candidates.begin(), candidates.end(),
      [](const auto& a, const auto& b) { return a.first > b.first; });
  if (candidates.empty()) {
    *why_not = "no verified pair with at least " +
               std::to_string(level.min_inliers) +
               " inliers and a non-planar geometry";
    return false;
  }
  std::string last;
  const int tries =
      std::min<int>(candidates.size(), options_.init_max_pairs_tried);
  for (int i = 0; i < tries; ++i) {
    if (InitializeFromPair(*candidates[i].second, level.min_angle_deg, &last,
                           how)) {
      return true;
    }
  }
  *why_not = "no initial pair worked (" + std::to_string(tries) +
             " tried; last: " + last + ")";
  return false;
}

void ModelBuilder::InitializeFromPoses(const std::map<ImageId, Pose>& poses) {
  for (const auto& [id, pose] : poses) Register(id, pose);
  Retriangulate();
  AdjustGlobally(false);
  FilterPoints(std::set<ImageId>(order_.begin(), order_.end()));
  Retriangulate();
}

void ModelBuilder::PlacePoses(const std::map<ImageId, Pose>& poses) {
  for (const auto& [id, pose] : poses) Register(id, pose);
  Retriangulate();
}

bool ModelBuilder::InitializeFromPair(const MapperPair& pair,
                                      double min_angle_deg,
                                      std::string* why_not, std::string* how) {
  const Image& image1 = rec_.image(pair.image_id1);
  const Image& image2 = rec_.image(pair.image_id2);
  const Camera& camera1 = rec_.camera(image1.camera_id);
  const Camera& camera2 = rec_.camera(image2.camera_id);
  const auto& matches = pair.geometry.inlier_matches;
  std::vector<cv::Point2d> p1, p2;
  for (const FeatureMatch& m : matches) {
    const Eigen::Vector2d a = PixelToNormalized(
        camera1.model, camera1.params.data(), image1.observations[m.idx1].xy);
    const Eigen::Vector2d b = PixelToNormalized(
        camera2.model, camera2.params.data(), image2.observations[m.idx2].xy);
    p1.emplace_back(a.x(), a.y());
    p2.emplace_back(b.x(), b.y());
  }
  cv::UsacParams usac;
  usac.threshold = options_.init_max_error_px /
                   (0.5 * (MeanFocal(camera1) + MeanFocal(camera2)));
  usac.confidence = 0.9999;
  usac.maxIterations = 10000;
  usac.randomGeneratorState = options_.seed;
  usac.isParallel = false;
  usac.sampler = cv::SAMPLING_UNIFORM;
  usac.score = cv::SCORE_METHOD_MSAC;
  usac.loMethod = cv::LOCAL_OPTIM_INNER_LO;
  const cv::Mat k = cv::Mat::eye(3, 3, CV_64F);
  cv::Mat mask;
  cv::Mat e;
  try {
    e = cv::findEssentialMat(p1, p2, k, k, cv::noArray(), cv::noArray(), mask,
                             usac);
  } catch (const cv::Exception& ex) {
    *why_not = std::string("essential matrix failed: ") + ex.err;
    return false;
  }
  if (e.rows != 3 || e.cols != 3) {
    *why_not = "no essential matrix";
    return false;
  }
  cv::Mat r, t;
  const int inliers = cv::recoverPose(e, p1, p2, k, r, t, mask);
  if (inliers < options_.init_min_points) {
    *why_not =
        "only " + std::to_string(inliers) + " matches in front of both cameras";
    return false;
  }
  Eigen::Matrix3d rotation;
  Eigen::Vector3d translation;
  for (int i = 0; i < 3; ++i) {
    translation[i] = t.at<double>(i);
    for (int j = 0; j < 3; ++j) rotation(i, j) = r.at<double>(i, j);
  }
  Register(pair.image_id1, Pose{});
  Register(pair.image_id2,
           Pose::FromRotationTranslation(rotation, translation));

  std::vector<double> angles;
  const Eigen::Vector3d c1 = rec_.image(pair.image_id1).pose.Center();
  const Eigen::Vector3d c2 = rec_.image(pair.image_id2).pose.Center();
  for (size_t i = 0; i < matches.size(); ++i) {
    if (!mask.at<uchar>(static_cast<int>(i))) continue;
    const TrackId* t1 = tracks_.Find(pair.image_id1, matches[i].idx1);
    const TrackId* t2 = tracks_.Find(pair.image_id2, matches[i].idx2);
    if (!t1 || !t2 || *t1 != *t2 || track_point_[*t1] != kNoPoint3D) continue;
    if (TriangulateTrackInto(*t1)) {
      angles.push_back(
          TriangulationAngleDeg(c1, c2, rec_.point(track_point_[*t1]).xyz));
    }
  }
  std::nth_element(angles.begin(), angles.begin() + angles.size() / 2,
                   angles.end());
  const double median_angle = angles.empty() ? 0 : angles[angles.size() / 2];
  if (static_cast<int>(angles.size()) < options_.init_min_points ||
      median_angle < min_angle_deg) {
    *why_not = "pair " + image1.name + " / " + image2.name + " gave " +
               std::to_string(angles.size()) + " points with median angle " +
               std::to_string(median_angle) + " deg";
    // Undo: back to an empty model.
    for (const auto& [pid, tid] : point_track_) SetTrackPoint(tid, kNoPoint3D);
    point_track_.clear();
    std::vector<Point3DId> ids;
    for (const auto& [pid, p] : rec_.points()) ids.push_back(pid);
    for (Point3DId pid : ids) rec_.DeletePoint(pid);
    for (ImageId id : order_) rec_.mutable_images().at(id).registered = false;
    registered_per_camera_.clear();
    order_.clear();
    return false;
  }
  AdjustGlobally(false);
  FilterPoints({pair.image_id1, pair.image_id2});
  if (how != nullptr) {
    char text[256];
    std::snprintf(text, sizeof text,
                  "%s / %s (%zu inliers, %zu points, median angle %.1f deg)",
                  image1.name.c_str(), image2.name.c_str(), matches.size(),
                  angles.size(), median_angle);
    *how = text;
  }
  return true;
}

void ModelBuilder::Register(ImageId image_id, const Pose& pose) {
  Image& image = rec_.mutable_images().at(image_id);
  image.pose = pose;
  image.registered = true;
  order_.push_back(image_id);
  ++registered_per_camera_[image.camera_id];
}

void ModelBuilder::SetTrackPoint(TrackId track, Point3DId point) {
  const bool had = track_point_[track] != kNoPoint3D;
  const bool has = point != kNoPoint3D;
  track_point_[track] = point;
  if (had == has) return;
  for (const TrackElement& el : tracks_.tracks[track]) {
    visible_count_[el.image_id] += has ? 1 : -1;
  }
}

std::vector<ImageId> ModelBuilder::NextImages(int min_visible) const {
  std::vector<std::pair<double, ImageId>> ranked;
  for (const auto& [id, image] : rec_.images()) {
    if (image.registered) continue;
    // The count kept up to date as points come and go: most images of a
    // large folder see nothing of the model yet, and scanning each one's
    // observations at every registration made the mapper's cost per
    // image grow with the folder.
    const auto count = visible_count_.find(id);
    if (count == visible_count_.end() || count->second < min_visible) continue;
    const std::vector<Eigen::Vector2d> seen = VisiblePoints(id);
    // An image linked to the model only through risky pairs goes after
    // those with a solid link.
    double link = 0;
    if (auto it = links_.find(id); it != links_.end()) {
      for (const auto& [other, weight] : it->second) {
        if (rec_.image(other).registered) link = std::max(link, weight);
      }
    }
    const Camera& camera = rec_.camera(image.camera_id);
    ranked.emplace_back(
        link * VisibilityScore(seen, camera.width, camera.height), id);
  }
  std::sort(ranked.begin(), ranked.end(), [](const auto& a, const auto& b) {
    return a.first != b.first ? a.first > b.first : a.second < b.second;
  });
  std::vector<ImageId> out;
  for (const auto& [score, id] : ranked) out.push_back(id);
  return out;
}

std::vector<Eigen::Vector2d> ModelBuilder::VisiblePoints(
    ImageId image_id) const {
  const Image& image = rec_.image(image_id);
  std::vector<Eigen::Vector2d> seen;
  for (Point2DIdx k = 0; k < image.observations.size(); ++k) {
    const TrackId* t = tracks_.Find(image_id, k);
    if (t && track_point_[*t] != kNoPoint3D) {
      seen.push_back(image.observations[k].xy);
    }
  }
  return seen;
}

bool ModelBuilder::RegisterImage(ImageId image_id,
                                 const AbsolutePoseOptions& pnp_options,
                                 double min_spread, std::string* why_not) {
  const Image& image = rec_.image(image_id);
  std::vector<Eigen::Vector2d> pixels;
  std::vector<Eigen::Vector3d> xyz;
  std::vector<std::pair<Point2DIdx, Point3DId>> links;
  for (Point2DIdx k = 0; k < image.observations.size(); ++k) {
    const TrackId* t = tracks_.Find(image_id, k);
    if (!t || track_point_[*t] == kNoPoint3D) continue;
    pixels.push_back(image.observations[k].xy);
    xyz.push_back(rec_.point(track_point_[*t]).xyz);
    links.emplace_back(k, track_point_[*t]);
  }
  AbsolutePoseOptions pnp = pnp_options;
  pnp.seed = options_.seed + static_cast<int>(image_id);
  AbsolutePoseResult result =
      EstimateAbsolutePose(rec_.camera(image.camera_id), pixels, xyz, pnp);
  // Verified tracks are mostly right, so PnP at a usable focal length
  // explains most of them; below half, the guess may be what is wrong.
  constexpr double kExplainedShare = 0.5;
  const bool guess_explains =
      result.success &&
      result.inliers.size() >= kExplainedShare * pixels.size();
  if (!guess_explains && FocalIsUntouchedGuess(image.camera_id)) {
    result = PoseWithSampledFocal(image.camera_id, pixels, xyz, pnp,
                                  std::move(result));
  }
  const Camera& camera = rec_.camera(image.camera_id);
  if (!result.success) {
    *why_not = result.failure;
    return false;
  }
  if (min_spread > 0) {
    std::vector<Eigen::Vector2d> inlier_pixels;
    for (size_t i : result.inliers) inlier_pixels.push_back(pixels[i]);
    const double spread =
        NarrowestSpread(inlier_pixels) / std::min(camera.width, camera.height);
    if (spread < min_spread) {
      char text[160];
      std::snprintf(text, sizeof text,
                    "PnP inliers clumped (spread %.2f of the image, "
                    "relaxed registration needs %.2f)",
                    spread, min_spread);
      *why_not = text;
      return false;
    }
  }
  Register(image_id, result.pose);
  std::set<Point3DId> linked;
  for (size_t i : result.inliers) {
    rec_.AddTrackElement(links[i].second, image_id, links[i].first);
    linked.insert(links[i].second);
  }
  // Non-linear refinement of the pose alone, robust to the last outliers.
  BundleAdjustmentConfig config;
  config.images = {image_id};
  config.constant_points = linked;
  BundleAdjustmentOptions ba = BaOptions();
  ba.refine_intrinsics = IntrinsicsRefinement::kNone;
  AdjustBundle(config, ba, &rec_);
  FilterPoints({image_id});
  return true;
}

std::vector<TrackElement> ModelBuilder::RegisteredElements(
    TrackId track) const {
  std::vector<TrackElement> elements;
  for (const TrackElement& el : tracks_.tracks[track]) {
    auto it = rec_.images().find(el.image_id);
    if (it != rec_.images().end() && it->second.registered) {
      elements.push_back(el);
    }
  }
  return elements;
}

bool ModelBuilder::TriangulateTrackInto(TrackId track) {
  const std::vector<TrackElement> elements = RegisteredElements(track);
  if (elements.size() < 2) return false;
  const auto tri = TriangulateTrack(rec_, elements, options_.triangulation);
  if (!tri) return false;
  AddTriangulatedPoint(track, elements, *tri);
  return true;
}

void ModelBuilder::AddTriangulatedPoint(
    TrackId track, const std::vector<TrackElement>& elements,
    const TriangulatedPoint& tri) {
  Point3D point;
  point.xyz = tri.xyz;
  Eigen::Vector3d color = Eigen::Vector3d::Zero();
  for (size_t i : tri.accepted) {
    const MapperImage* mi = input_image_.at(elements[i].image_id);
    const auto& c = mi->keypoints[elements[i].point2d_idx].color;
    color += Eigen::Vector3d(c[0], c[1], c[2]);
  }
  color /= tri.accepted.size();
  for (int i = 0; i < 3; ++i) {
    point.color[i] = static_cast<uint8_t>(std::lround(color[i]));
  }
  const Point3DId id = rec_.AddPoint(point);
  for (size_t i : tri.accepted) {
    rec_.AddTrackElement(id, elements[i].image_id, elements[i].point2d_idx);
  }
  SetTrackPoint(track, id);
  point_track_[id] = track;
}

size_t ModelBuilder::TriangulateImage(ImageId image_id) {
  size_t created = 0;
  const size_t n = rec_.image(image_id).observations.size();
  for (Point2DIdx k = 0; k < n; ++k) {
    const TrackId* t = tracks_.Find(image_id, k);
    if (!t) continue;
    if (track_point_[*t] == kNoPoint3D) {
      created += TriangulateTrackInto(*t);
      continue;
    }
    ContinueTrack(image_id, k, *t);
  }
  return created;
}

void ModelBuilder::ContinueTrack(ImageId image_id, Point2DIdx k,
                                 TrackId track) {
  // Continue an existing point's track when the feature agrees with it.
  const Observation& obs = rec_.image(image_id).observations[k];
  if (obs.HasPoint3D()) return;
  Observation candidate = obs;
  candidate.point3d_id = track_point_[track];
  const auto r = rec_.Residual(rec_.image(image_id), candidate);
  if (r && r->norm() <= options_.filter_max_reprojection_px) {
    rec_.AddTrackElement(track_point_[track], image_id, k);
  }
}

bool ModelBuilder::FocalIsUntouchedGuess(CameraId camera_id) const {
  if (FocalLengthTrusted(input_, camera_id)) return false;
  // A camera some registered image uses has been adjusted with it.
  const auto used = registered_per_camera_.find(camera_id);
  return used == registered_per_camera_.end() || used->second == 0;
}

AbsolutePoseResult ModelBuilder::PoseWithSampledFocal(
    CameraId camera_id, const std::vector<Eigen::Vector2d>& pixels,
    const std::vector<Eigen::Vector3d>& xyz, const AbsolutePoseOptions& pnp,
    AbsolutePoseResult at_guess) {
  // The guess (1.2 times the longest side without EXIF) can be off by a
  // factor of two either way (a zoom, a crop), and PnP at a wrong focal
  // length explains only the correspondences near the image centre. As
  // COLMAP's registration does for a camera without a prior, PnP is tried
  // over a grid of focal lengths, here 0.5 to 2 times the guess in steps
  // of 2^(1/6) (12%: within the reach of the pose-and-intrinsics
  // adjustment that follows), and the one with the most inliers is kept.
  // A sampled value must beat the guess by a tenth more inliers (an
  // equal count is noise, not evidence), so a right guess stays.
  Camera& camera = rec_.mutable_cameras().at(camera_id);
  const double guess = MeanFocalLength(camera.model, camera.params.data());
  double best_focal = guess;
  size_t best_inliers = at_guess.success ? at_guess.inliers.size() : 0;
  const size_t to_beat = best_inliers + std::max<size_t>(1, best_inliers / 10);
  AbsolutePoseResult best = std::move(at_guess);
  Camera trial = camera;
  AbsolutePoseOptions sample = pnp;
  // Each trial is a search, not the final estimate: fewer RANSAC rounds
  // (a right focal length leaves a high inlier ratio, found in few).
  sample.max_iterations = std::min(pnp.max_iterations, 1000);
  for (int step = -6; step <= 6; ++step) {
    if (step == 0) continue;
    const double focal = guess * std::pow(2.0, step / 6.0);
    SetFocalLength(trial.model, trial.params.data(), focal);
    AbsolutePoseResult r = EstimateAbsolutePose(trial, pixels, xyz, sample);
    if (r.success && r.inliers.size() >= to_beat &&
        r.inliers.size() > best_inliers) {
      best_inliers = r.inliers.size();
      best_focal = focal;
      best = std::move(r);
    }
  }
  SetFocalLength(camera.model, camera.params.data(), best_focal);
  return best;
}

std::set<CameraId> ModelBuilder::HeldCameras() const {
  std::set<CameraId> held;
  if (options_.refine_known != IntrinsicsRefinement::kNone) return held;
  for (const auto& [cid, known] : input_.prior_focal_known) {
    if (known) held.insert(cid);
  }
  return held;
}

BundleAdjustmentOptions ModelBuilder::BaOptions() const {
  BundleAdjustmentOptions ba;
  ba.loss = LossType::kHuber;
  ba.loss_scale = options_.loss_scale_px;
  ba.num_threads = options_.ba_threads;
  ba.max_iterations = options_.global_ba_max_iterations;
  ba.refine_intrinsics = options_.refine_unknown;
  return ba;
}

void ModelBuilder::AdjustLocally(ImageId image_id) {
  // Neighbours: registered images sharing the most points with the new one.
  std::map<ImageId, int> shared;
  std::set<Point3DId> local_points;
  for (const Observation& obs : rec_.image(image_id).observations) {
    if (!obs.HasPoint3D()) continue;
    for (const TrackElement& el : rec_.point(obs.point3d_id).track) {
      if (el.image_id != image_id) ++shared[el.image_id];
    }
  }
  std::vector<std::pair<int, ImageId>> ranked;
  for (const auto& [id, count] : shared) ranked.emplace_back(-count, id);
  std::sort(ranked.begin(), ranked.end());
  std::set<ImageId> local = {image_id};
  for (const auto& [count, id] : ranked) {
    if (static_cast<int>(local.size()) >= options_.local_ba_images) break;
    local.insert(id);
  }
  for (ImageId id : local) {
    for (const Observation& obs : rec_.image(id).observations) {
      if (obs.HasPoint3D()) local_points.insert(obs.point3d_id);
    }
  }
  BundleAdjustmentConfig config;
  config.points = local_points;
  config.gauge = GaugeFixing::kFirstImage;
  for (Point3DId pid : local_points) {
    for (const TrackElement& el : rec_.point(pid).track) {
      config.images.insert(el.image_id);
      if (!local.count(el.image_id)) config.constant_poses.insert(el.image_id);
    }
  }
  config.constant_cameras = HeldCameras();
  // A camera that also took registered images outside the window is held:
  // six images and their points would pull the intrinsics of the whole
  // folder's camera towards their own corner, and each step would cost
  // the coupling of that camera with every observation; the whole-model
  // adjustments refine it. A camera of the window's images only (a photo
  // of its own camera) is refined here, as it must be before the next
  // registration leans on it.
  std::map<CameraId, int> in_window;
  for (ImageId id : local) ++in_window[rec_.image(id).camera_id];
  for (const auto& [camera, count] : in_window) {
    if (registered_per_camera_.at(camera) > count) {
      config.constant_cameras.insert(camera);
    }
  }
  BundleAdjustmentOptions ba = BaOptions();
  // A local refinement: it need only bring the window close enough for
  // filtering and the next registration (whole-model adjustments follow
  // at geometric intervals, the last to 1e-5), so it stops once an
  // iteration gains less than 1e-4 of the cost, at most 25 iterations.
  ba.max_iterations = 25;
  ba.function_tolerance = options_.local_ba_function_tolerance;
  // Only the last whole-model adjustment's diagnosis is reported.
  ba.diagnose = false;
  AdjustBundle(config, ba, &rec_);
  FilterPoints(local);
}

void ModelBuilder::AdjustGlobally(bool with_covariance) {
  BundleAdjustmentConfig config;
  // The scale is held only where the covariance needs a fixed gauge.
  config.gauge = with_covariance ? GaugeFixing::kFirstImageAndScale
                                 : GaugeFixing::kFirstImage;
  config.constant_cameras = HeldCameras();
  BundleAdjustmentOptions ba = BaOptions();
  ba.compute_covariance = with_covariance;
  // Only the last adjustment (the one with covariance) must converge
  // tightly: filtering and re-triangulation change every earlier one's
  // problem right after it.
  ba.function_tolerance = with_covariance
                              ? options_.final_ba_function_tolerance
                              : options_.intermediate_ba_function_tolerance;
  if (next_global_tolerance_ > 0) {
    ba.function_tolerance =
        std::min(ba.function_tolerance, next_global_tolerance_);
    next_global_tolerance_ = 0;
  }
  // The diagnosis report.json carries is the last adjustment's (the one
  // with covariance); an earlier one's would be thrown away (0.16 s each
  // on bonsai's 292 images, at every registration for local ones).
  ba.diagnose = with_covariance;
  last_ba_ = AdjustBundle(config, ba, &rec_);
}

size_t ModelBuilder::DeregisterImplausibleImages(
    std::map<ImageId, std::string>* why) {
  const std::set<CameraId> held = HeldCameras();
  std::vector<ImageId> out;
  for (ImageId id : order_) {
    const CameraId camera_id = rec_.image(id).camera_id;
    if (held.count(camera_id) || registered_per_camera_.at(camera_id) != 1) {
      continue;
    }
    const Camera& prior = input_.cameras.at(camera_id);
    const std::string reason = ImplausibleIntrinsics(
        rec_.camera(camera_id),
        MeanFocalLength(prior.model, prior.params.data()));
    if (reason.empty()) continue;
    (*why)[id] = "taken out after the adjustment: " + reason;
    out.push_back(id);
  }
  // A model left below the smallest one kept would be dropped, and the
  // next model would start from the same pair again: the images stay.
  if (order_.size() - out.size() <
      static_cast<size_t>(std::max(2, options_.min_model_images))) {
    for (ImageId id : out) why->erase(id);
    return 0;
  }
  for (ImageId id : out) {
    Image& image = rec_.mutable_images().at(id);
    for (Point2DIdx k = 0; k < image.observations.size(); ++k) {
      if (image.observations[k].HasPoint3D()) UnlinkObservation(id, k);
    }
    image.registered = false;
    --registered_per_camera_[image.camera_id];
    rec_.mutable_cameras().at(image.camera_id).params =
        input_.cameras.at(image.camera_id).params;
    order_.erase(std::find(order_.begin(), order_.end(), id));
  }
  return out.size();
}

void ModelBuilder::AdjustPoints() {
  BundleAdjustmentOptions ba = BaOptions();
  ba.function_tolerance = options_.intermediate_ba_function_tolerance;
  AdjustPointsAlone(ba, &rec_);
}

void ModelBuilder::UnlinkObservation(ImageId image_id, Point2DIdx idx) {
  const Point3DId pid = rec_.image(image_id).observations[idx].point3d_id;
  if (rec_.DeleteTrackElement(image_id, idx)) {
    SetTrackPoint(point_track_.at(pid), kNoPoint3D);
    point_track_.erase(pid);
  }
}

size_t ModelBuilder::FilterPoints(const std::set<ImageId>& images) {
  // The checks read the model and do not change with each other's
  // removals (unlinking an observation moves no point or pose), so they
  // run on the BA's threads; the removals are then made in the order of
  // the sequential loop (images by id, features in order; points by id),
  // with the same result on any thread count.
  const std::vector<ImageId> ids(images.begin(), images.end());
  std::vector<std::vector<Point2DIdx>> far(ids.size());
  ParallelFor(ids.size(), options_.ba_threads, [&](size_t i) {
    const Image& image = rec_.image(ids[i]);
    for (Point2DIdx k = 0; k < image.observations.size(); ++k) {
      const Observation& obs = image.observations[k];
      if (!obs.HasPoint3D()) continue;
      const auto r = rec_.Residual(image, obs);
      if (!r || r->norm() > options_.filter_max_reprojection_px) {
        far[i].push_back(k);
      }
    }
  });
  size_t removed = 0;
  std::vector<Point3DId> touched;
  for (size_t i = 0; i < ids.size(); ++i) {
    const Image& image = rec_.image(ids[i]);
    auto next_far = far[i].begin();
    for (Point2DIdx k = 0; k < image.observations.size(); ++k) {
      // (A point that lost its last other view is gone with it.)
      const Observation& obs = image.observations[k];
      const bool is_far = next_far != far[i].end() && *next_far == k;
      if (is_far) ++next_far;
      if (!obs.HasPoint3D()) continue;
      if (is_far) {
        UnlinkObservation(ids[i], k);
        ++removed;
      } else {
        touched.push_back(obs.point3d_id);
      }
    }
  }
  std::sort(touched.begin(), touched.end());
  touched.erase(std::unique(touched.begin(), touched.end()), touched.end());
  // Each image's centre once (a pose's centre is built from its
  // angle-axis each time it is asked for).
  std::unordered_map<ImageId, Eigen::Vector3d> center;
  for (ImageId id : order_) center[id] = rec_.image(id).pose.Center();
  std::vector<char> narrow(touched.size(), 0);
  ParallelFor(touched.size(), options_.ba_threads, [&](size_t i) {
    const auto it = rec_.points().find(touched[i]);
    if (it == rec_.points().end()) return;
    std::vector<Eigen::Vector3d> centers;
    for (const TrackElement& el : it->second.track) {
      const auto c = center.find(el.image_id);
      centers.push_back(c != center.end()
                            ? c->second
                            : rec_.image(el.image_id).pose.Center());
    }
    narrow[i] = MaxTriangulationAngleDeg(centers, it->second.xyz) <
                options_.filter_min_angle_deg;
  });
  for (size_t i = 0; i < touched.size(); ++i) {
    const Point3DId pid = touched[i];
    if (!narrow[i] || !rec_.points().count(pid)) continue;
    SetTrackPoint(point_track_.at(pid), kNoPoint3D);
    point_track_.erase(pid);
    rec_.DeletePoint(pid);
    ++removed;
  }
  return removed;
}

const std::vector<std::pair<Point2DIdx, TrackId>>& ModelBuilder::FeatureTracks(
    ImageId image_id) const {
  static const std::vector<std::pair<Point2DIdx, TrackId>> kNone;
  const auto it = image_tracks_.find(image_id);
  return it == image_tracks_.end() ? kNone : it->second;
}

size_t ModelBuilder::Retriangulate() {
  // Every track without a point that two registered images see, in the
  // order the images and their features would visit them: the
  // triangulations are independent of one another, so they run on the BA's
  // threads and are added in that order (the same point ids on any thread
  // count). A track that fails is tried once, where the visit by image
  // tried it again at each of its features.
  std::vector<TrackId> candidates;
  std::vector<bool> seen(tracks_.tracks.size(), false);
  for (ImageId id : order_) {
    for (const auto& [k, t] : FeatureTracks(id)) {
      if (seen[t] || track_point_[t] != kNoPoint3D) continue;
      seen[t] = true;
      candidates.push_back(t);
    }
  }
  std::vector<std::vector<TrackElement>> elements(candidates.size());
  std::vector<std::optional<TriangulatedPoint>> triangulated(candidates.size());
  ParallelFor(candidates.size(), options_.ba_threads, [&](size_t i) {
    elements[i] = RegisteredElements(candidates[i]);
    if (elements[i].size() < 2) return;
    triangulated[i] =
        TriangulateTrack(rec_, elements[i], options_.triangulation);
  });
  size_t created = 0;
  for (size_t i = 0; i < candidates.size(); ++i) {
    if (!triangulated[i]) continue;
    AddTriangulatedPoint(candidates[i], elements[i], *triangulated[i]);
    ++created;
  }
  // Then every feature of a track with a point joins it if the point
  // explains it (as TriangulateImage continues tracks).
  for (ImageId id : order_) {
    for (const auto& [k, t] : FeatureTracks(id)) {
      if (track_point_[t] != kNoPoint3D) ContinueTrack(id, k, t);
    }
  }
  return created;
}

}  // namespace vantage::internal
