#include "pipeline/sfm/global_mapper.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <random>
#include <set>
#include <unordered_map>

#include "pipeline/base/stopwatch.h"
#include "pipeline/global/cycle_check.h"
#include "pipeline/global/tree_positions.h"
#include "pipeline/sfm/model_builder.h"
#include "pipeline/sfm/model_growth.h"
#include "pipeline/sfm/relative_rotations.h"

namespace vantage {

namespace {

constexpr double kDegPerRad = 180.0 / M_PI;

// The angle that `px` pixels at the image mean at focal length `focal_px`.
double PixelsToDeg(double px, double focal_px) {
  return std::atan2(px, focal_px) * kDegPerRad;
}

// Connected components of the images through the given edges, largest
// first (ties: the smallest image id first), each sorted.
std::vector<std::vector<ImageId>> Components(
    const std::vector<RelativeRotation>& edges) {
  std::map<ImageId, ImageId> parent;
  auto find = [&](ImageId x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  for (const RelativeRotation& e : edges) {
    parent.emplace(e.image1, e.image1);
    parent.emplace(e.image2, e.image2);
  }
  for (const RelativeRotation& e : edges) {
    const ImageId a = find(e.image1), b = find(e.image2);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);
  }
  std::map<ImageId, std::vector<ImageId>> by_root;
  for (const auto& [id, p] : parent) by_root[find(id)].push_back(id);
  std::vector<std::vector<ImageId>> out;
  for (auto& [root, members] : by_root) out.push_back(std::move(members));
  std::stable_sort(out.begin(), out.end(), [](const auto& a, const auto& b) {
    return a.size() > b.size();
  });
  return out;
}

// The tracks `chosen` of `tracks` as a track set of their own.
TrackSet SubsetOf(const TrackSet& tracks, const std::vector<TrackId>& chosen) {
  TrackSet subset;
  subset.tracks.reserve(chosen.size());
  for (TrackId t : chosen) {
    for (const TrackElement& el : tracks.tracks[t]) {
      subset.track_of[TrackSet::Key(el.image_id, el.point2d_idx)] =
          static_cast<TrackId>(subset.tracks.size());
    }
    subset.tracks.push_back(tracks.tracks[t]);
  }
  return subset;
}

// The gates of one refinement round: the incremental mapper's, widened.
MapperOptions WidenedGates(const MapperOptions& options, double factor,
                           int max_iterations, double function_tolerance) {
  MapperOptions o = options;
  o.triangulation.max_reprojection_px *= factor;
  o.filter_max_reprojection_px *= factor;
  o.loss_scale_px *= factor;
  o.global_ba_max_iterations = max_iterations;
  o.intermediate_ba_function_tolerance = function_tolerance;
  return o;
}

// Registered images of a builder with at least `min_points` observations
// of 3D points, and their poses: an image the adjustment left with fewer
// was placed wrongly and goes back to PnP.
std::map<ImageId, Pose> SupportedPoses(const internal::ModelBuilder& builder,
                                       int min_points) {
  std::map<ImageId, Pose> poses;
  for (const auto& [id, image] : builder.reconstruction().images()) {
    if (image.registered && NumPointsSeen(image) >= min_points) {
      poses[id] = image.pose;
    }
  }
  return poses;
}

// One component of the view graph placed by the global steps and grown;
// false (and `why`) if too little of it could be placed.
class ComponentPlacer {
 public:
  ComponentPlacer(const MapperInput& input, const TrackSet& tracks,
                  const MapperOptions& options,
                  const GlobalMapperOptions& global,
                  const MapperCallbacks& callbacks,
                  const std::map<CameraId, Camera>& cameras)
      : input_(input),
        tracks_(tracks),
        options_(options),
        global_(global),
        callbacks_(callbacks),
        cameras_(cameras) {
    for (const MapperImage& image : input.images) {
      images_[image.image_id] = &image;
    }
  }

  bool Place(const std::vector<ImageId>& component,
             const std::vector<RelativeRotation>& edges,
             const std::vector<double>& focal_px, size_t model_index,
             std::map<ImageId, std::string>* failures, MapperModel* model,
             std::string* why) {
    const std::set<ImageId> members(component.begin(), component.end());
    Stopwatch step;
    const std::map<ImageId, Eigen::Matrix3d> rotations =
        AverageAndFilter(edges, focal_px);
    Timed("rotation averaging", step, rotations.size());
    if (rotations.size() < 2) {
      *why = "rotation averaging placed fewer than two images";
      return false;
    }
    std::map<ImageId, Pose> poses = Position(rotations);
    Timed("global positioning", step, poses.size());
    if (static_cast<int>(poses.size()) < options_.min_model_images) {
      *why = "global positioning placed only " + std::to_string(poses.size()) +
             " images";
      return false;
    }
    const size_t positioned = poses.size();
    // The wide rounds only bring the positioned poses inside the normal
    // gates, so they adjust the tracks positioning used (each image's
    // longest, a few hundred an image) rather than every track: the
    // same poses from a third of the observations, measured in README
    // "Mappers". Every track is triangulated and adjusted after them.
    const TrackSet round_tracks = SubsetOf(tracks_, positioning_chosen_);
    for (double factor : global_.refinement_gate_factors) {
      const MapperOptions wide =
          WidenedGates(options_, factor, global_.refinement_max_iterations,
                       global_.refinement_function_tolerance);
      internal::ModelBuilder round(input_, round_tracks, members, wide,
                                   &cameras_);
      round.InitializeFromPoses(poses);
      poses = SupportedPoses(round, options_.registration.min_inliers);
      cameras_ = round.reconstruction().cameras();
      Timed(
          "adjustment with gates x" + std::to_string(static_cast<int>(factor)),
          step, poses.size());
    }
    if (static_cast<int>(poses.size()) < options_.min_model_images) {
      *why = "the adjustment kept only " + std::to_string(poses.size()) +
             " images";
      return false;
    }
    internal::ModelBuilder builder(input_, tracks_, members, options_,
                                   &cameras_);
    builder.PlacePoses(poses);
    Timed("triangulation of every track", step, builder.num_registered());
    // The linear triangulation leaves every point off its least-squares
    // position. Moving the points alone (each its own 3-parameter problem,
    // no reduced camera system) costs a fraction of a joint iteration, and
    // the joint adjustment that follows then starts from there: on bonsai
    // (292 images, 640k observations) 9 joint iterations instead of 18;
    // the points alone take 0.2 s there (0.7 s as a joint adjustment with
    // everything else held, which iterated every point 16 times).
    builder.AdjustPoints();
    Timed("points adjustment", step, builder.num_registered());
    builder.TightenNextGlobalAdjustment(
        global_.whole_model_ba_function_tolerance);
    char text[512];
    std::snprintf(
        text, sizeof text,
        "global mapper: %zu of %zu images placed by rotation averaging "
        "(%zu pairs, %zu disagreeing removed), %zu by positioning (%zu "
        "tracks, %zu rays), %zu kept by the adjustment",
        rotations.size(), component.size(), edges.size(), removed_, positioned,
        positioning_tracks_, positioning_rays_, poses.size());
    *model = internal::GrowModel(builder, options_, callbacks_, model_index,
                                 input_.images.size(), failures);
    model->origin = text;
    internal::Note(callbacks_, std::string("mapper: ") + text);
    return true;
  }

  const std::map<CameraId, Camera>& cameras() const { return cameras_; }

 private:
  // One line per step with its time, for the log: where the time goes.
  void Timed(const std::string& what, Stopwatch& step, size_t images) {
    char text[200];
    std::snprintf(text, sizeof text, "global mapper: %s: %zu images, %.1f s",
                  what.c_str(), images, step.Lap());
    internal::Note(callbacks_, text);
  }

  // Rotation averaging, then again without the pairs that disagree.
  std::map<ImageId, Eigen::Matrix3d> AverageAndFilter(
      const std::vector<RelativeRotation>& edges,
      const std::vector<double>& focal_px) {
    RotationAveragingResult first = AverageRotations(edges, global_.rotation);
    std::vector<RelativeRotation> agreeing;
    for (size_t e = 0; e < edges.size(); ++e) {
      const double limit =
          PixelsToDeg(global_.max_rotation_residual_px, focal_px[e]);
      if (first.residual_deg[e] >= 0 && first.residual_deg[e] <= limit) {
        agreeing.push_back(edges[e]);
      }
    }
    removed_ = edges.size() - agreeing.size();
    agreeing_ = agreeing;
    if (removed_ == 0) return first.rotations;
    return AverageRotations(agreeing, global_.rotation).rotations;
  }

  // Per image, its tracks with at least three placed views (two rays fix
  // nothing the pair's epipolar geometry did not), longest first (ties:
  // the lower id); the union of every image's first `per_image`.
  std::vector<TrackId> ChooseTracks(
      const std::map<ImageId, Eigen::Matrix3d>& rotations,
      int per_image) const {
    std::map<ImageId, std::vector<std::pair<size_t, TrackId>>> candidates;
    for (TrackId t = 0; t < tracks_.tracks.size(); ++t) {
      size_t placed = 0;
      for (const TrackElement& el : tracks_.tracks[t]) {
        placed += rotations.count(el.image_id);
      }
      if (placed < 3) continue;
      for (const TrackElement& el : tracks_.tracks[t]) {
        if (rotations.count(el.image_id)) {
          candidates[el.image_id].emplace_back(placed, t);
        }
      }
    }
    std::set<TrackId> chosen;
    for (auto& [id, list] : candidates) {
      const size_t k = std::min<size_t>(list.size(), per_image);
      std::partial_sort(list.begin(), list.begin() + k, list.end(),
                        [](const auto& a, const auto& b) {
                          return a.first != b.first ? a.first > b.first
                                                    : a.second < b.second;
                        });
      for (size_t i = 0; i < k; ++i) chosen.insert(list[i].second);
    }
    return {chosen.begin(), chosen.end()};
  }

  // The world-frame rays of the tracks' placed observations; camera
  // indices follow `camera_ids`, point indices the tracks' order.
  std::vector<PositioningObservation> Rays(
      const std::vector<TrackId>& chosen,
      const std::map<ImageId, Eigen::Matrix3d>& rotations,
      const std::map<ImageId, uint32_t>& camera_index,
      std::vector<int>* rays_per_image) const {
    std::vector<PositioningObservation> rays;
    rays_per_image->assign(camera_index.size(), 0);
    for (uint32_t point = 0; point < chosen.size(); ++point) {
      for (const TrackElement& el : tracks_.tracks[chosen[point]]) {
        auto it = camera_index.find(el.image_id);
        if (it == camera_index.end()) continue;
        const MapperImage& image = *images_.at(el.image_id);
        const Camera& camera = cameras_.at(image.camera_id);
        const Keypoint& k = image.keypoints[el.point2d_idx];
        const Eigen::Vector2d n = PixelToNormalized(
            camera.model, camera.params.data(), Eigen::Vector2d(k.x, k.y));
        PositioningObservation o;
        o.camera = it->second;
        o.point = point;
        o.direction = (rotations.at(el.image_id).transpose() *
                       Eigen::Vector3d(n.x(), n.y(), 1.0))
                          .normalized();
        // Rays of a camera whose focal length is a guess bend with it.
        auto known = input_.prior_focal_known.find(image.camera_id);
        o.weight = known != input_.prior_focal_known.end() && known->second
                       ? 1.0
                       : 0.5;
        rays.push_back(o);
        ++(*rays_per_image)[it->second];
      }
    }
    return rays;
  }

  GlobalPositioningResult Solve(
      const std::vector<TrackId>& chosen,
      const std::map<ImageId, Eigen::Matrix3d>& rotations,
      const std::map<ImageId, uint32_t>& camera_index,
      std::vector<int>* rays_per_image) {
    const std::vector<PositioningObservation> rays =
        Rays(chosen, rotations, camera_index, rays_per_image);
    GlobalPositioningOptions positioning = global_.positioning;
    positioning.seed = static_cast<uint32_t>(options_.seed);
    positioning.threads = global_.threads;
    // The pairs' translations as camera-to-camera rays: c1 - c2 lies along
    // R2^T t (x2 = R x1 + t, t = R2 (c1 - c2)).
    std::vector<CameraDirection> directions;
    if (global_.pair_direction_weight > 0) {
      for (const RelativeRotation& e : agreeing_) {
        auto i1 = camera_index.find(e.image1), i2 = camera_index.find(e.image2);
        if (i1 == camera_index.end() || i2 == camera_index.end() ||
            e.translation.squaredNorm() < 0.5) {
          continue;
        }
        CameraDirection d;
        d.observer = i2->second;
        d.target = i1->second;
        d.direction = rotations.at(e.image2).transpose() * e.translation;
        d.weight = global_.pair_direction_weight;
        directions.push_back(d);
      }
    }
    const GlobalPositioningResult solved = PositionCamerasAndPoints(
        camera_index.size(), chosen.size(), rays, positioning, directions,
        StartCenters(rotations, camera_index));
    char text[240];
    std::snprintf(text, sizeof text,
                  "global mapper: positioning: %zu tracks, %zu rays, %d "
                  "iterations, cost %.4g -> %.4g",
                  chosen.size(), rays.size(), solved.iterations,
                  solved.initial_cost, solved.final_cost);
    internal::Note(callbacks_, text);
    positioning_tracks_ = chosen.size();
    positioning_rays_ = rays.size();
    return solved;
  }

  // The centres chained along the pairs' spanning tree (tree_positions.h:
  // a chain of images keeps its shape); an image the tree does not reach
  // starts at a seeded random point of the others' bounding box. Empty
  // (GLOMAP's random start) when no pair has a translation.
  std::vector<Eigen::Vector3d> StartCenters(
      const std::map<ImageId, Eigen::Matrix3d>& rotations,
      const std::map<ImageId, uint32_t>& camera_index) const {
    const std::map<ImageId, Eigen::Vector3d> tree =
        SpanningTreeCenters(agreeing_, rotations);
    if (tree.empty()) return {};
    Eigen::Vector3d low = tree.begin()->second, high = low;
    for (const auto& [id, c] : tree) {
      low = low.cwiseMin(c);
      high = high.cwiseMax(c);
    }
    std::mt19937 rng(static_cast<uint32_t>(options_.seed));
    std::uniform_real_distribution<double> uniform(0.0, 1.0);
    std::vector<Eigen::Vector3d> centers(camera_index.size());
    for (const auto& [id, index] : camera_index) {
      auto it = tree.find(id);
      if (it != tree.end()) {
        centers[index] = it->second;
      } else {
        const double x = uniform(rng), y = uniform(rng), z = uniform(rng);
        centers[index] =
            low + Eigen::Vector3d(x, y, z).cwiseProduct(high - low);
      }
    }
    return centers;
  }

  // Camera centres and the sample of tracks from the rays, then the poses.
  std::map<ImageId, Pose> Position(
      const std::map<ImageId, Eigen::Matrix3d>& rotations) {
    std::map<ImageId, uint32_t> camera_index;
    std::vector<ImageId> camera_ids;
    for (const auto& [id, r] : rotations) {
      camera_index[id] = static_cast<uint32_t>(camera_ids.size());
      camera_ids.push_back(id);
    }
    std::vector<int> rays_per_image;
    positioning_chosen_ =
        ChooseTracks(rotations, global_.positioning_tracks_per_image);
    const GlobalPositioningResult solved =
        Solve(positioning_chosen_, rotations, camera_index, &rays_per_image);
    std::map<ImageId, Pose> poses;
    if (!solved.usable) return poses;
    for (size_t i = 0; i < camera_ids.size(); ++i) {
      if (rays_per_image[i] < global_.min_positioning_observations) continue;
      const Eigen::Matrix3d& r = rotations.at(camera_ids[i]);
      poses[camera_ids[i]] =
          Pose::FromRotationTranslation(r, -r * solved.centers[i]);
    }
    return poses;
  }

  const MapperInput& input_;
  const TrackSet& tracks_;
  const MapperOptions& options_;
  const GlobalMapperOptions& global_;
  const MapperCallbacks& callbacks_;
  std::map<CameraId, Camera> cameras_;
  std::unordered_map<ImageId, const MapperImage*> images_;
  std::vector<RelativeRotation> agreeing_;   // pairs kept by averaging
  std::vector<TrackId> positioning_chosen_;  // tracks positioning used
  size_t removed_ = 0;
  size_t positioning_tracks_ = 0;
  size_t positioning_rays_ = 0;
};

}  // namespace

MapperInput RestrictedTo(const MapperInput& input,
                         const std::set<ImageId>& images) {
  MapperInput part;
  part.cameras = input.cameras;
  part.prior_focal_known = input.prior_focal_known;
  part.calibration_given = input.calibration_given;
  for (const MapperImage& image : input.images) {
    if (images.count(image.image_id)) part.images.push_back(image);
  }
  for (const MapperPair& pair : input.pairs) {
    if (images.count(pair.image_id1) && images.count(pair.image_id2)) {
      part.pairs.push_back(pair);
    }
  }
  return part;
}

std::string GlobalMapperOptions::Check() const {
  if (std::string why = rotation.Check(); !why.empty()) return why;
  if (std::string why = positioning.Check(); !why.empty()) return why;
  if (!(max_cycle_error_px > 0)) return "global mapper: cycle gate must be > 0";
  if (!(max_rotation_residual_px > 0)) {
    return "global mapper: rotation residual gate must be > 0";
  }
  if (positioning_tracks_per_image < 1) {
    return "global mapper: positioning tracks per image must be >= 1";
  }
  if (min_positioning_observations < 1) {
    return "global mapper: min positioning observations must be >= 1";
  }
  for (double f : refinement_gate_factors) {
    if (!(f >= 1)) return "global mapper: gate factors must be >= 1";
  }
  if (refinement_max_iterations < 1) {
    return "global mapper: refinement iterations must be >= 1";
  }
  if (!(refinement_function_tolerance > 0)) {
    return "global mapper: refinement tolerance must be > 0";
  }
  if (threads < 1) return "global mapper: threads must be >= 1";
  if (!(whole_model_ba_function_tolerance > 0)) {
    return "global mapper: whole-model BA tolerance must be > 0";
  }
  if (cluster_images < 2) return "--cluster-images must be >= 2";
  if (!(cluster_overlap >= 0 && cluster_overlap <= 1)) {
    return "clustered mapper: overlap must be in [0, 1]";
  }
  return "";
}

MapperResult RunGlobalMapper(const MapperInput& input,
                             const MapperOptions& options,
                             const GlobalMapperOptions& global,
                             const MapperCallbacks& callbacks) {
  MapperResult result;
  const TrackSet tracks = BuildTracks(input);
  result.num_tracks = tracks.tracks.size();
  result.num_conflicting_matches = tracks.num_conflicting_matches;

  const ViewGraphEdges graph =
      RelativeRotationsOf(input, options.init_max_error_px, global.threads,
                          static_cast<uint32_t>(options.seed));
  std::vector<double> loop_tolerance(graph.rotations.size());
  for (size_t e = 0; e < graph.rotations.size(); ++e) {
    loop_tolerance[e] =
        PixelsToDeg(global.max_cycle_error_px, graph.focal_px[e]);
  }
  const CycleCheckResult loops =
      CheckTriangles(graph.rotations, loop_tolerance);
  std::vector<RelativeRotation> kept;
  std::vector<double> kept_focal;
  for (size_t e = 0; e < graph.rotations.size(); ++e) {
    if (!loops.consistent[e]) continue;
    kept.push_back(graph.rotations[e]);
    kept_focal.push_back(graph.focal_px[e]);
  }
  char text[320];
  std::snprintf(text, sizeof text,
                "global mapper: %zu pairs with a rotation (%zu estimated "
                "here, %zu without, %zu chained left out), %zu of %zu "
                "triangles closed, %zu pairs in no closed triangle removed",
                graph.rotations.size(), graph.estimated_here,
                graph.without_rotation, graph.chained_left_out,
                loops.closed_triangles, loops.triangles, loops.removed);
  internal::Note(callbacks, std::string("mapper: ") + text);
  // Right pairs close their triangles within the three pairs' verification
  // error, and a wrong pair breaks only the triangles it is in. When most
  // triangles stay open, it is not a few wrong pairs but the rotations in
  // general: focal lengths that are guesses or wrong (internet photos
  // without EXIF, crops), strong distortion. Rotation averaging cannot
  // repair that; the incremental mapper, which refines each camera as it
  // registers it, takes the whole input.
  if (loops.triangles > 0 && 2 * loops.closed_triangles < loops.triangles) {
    char why[240];
    std::snprintf(why, sizeof why,
                  "only %zu of %zu triangles of pairs closed: the relative "
                  "rotations disagree in general (focal lengths guessed or "
                  "wrong?)",
                  loops.closed_triangles, loops.triangles);
    internal::Note(callbacks, std::string("mapper: global mapper: ") + why +
                                  "; the incremental mapper takes all " +
                                  std::to_string(input.images.size()) +
                                  " images");
    MapperResult incremental = RunIncrementalMapper(input, options, callbacks);
    incremental.fallback_to_incremental = why;
    return incremental;
  }

  std::map<ImageId, std::string> failures;
  std::vector<MapperModel> models;
  std::map<CameraId, Camera> cameras = input.cameras;
  for (const std::vector<ImageId>& component : Components(kept)) {
    if (static_cast<int>(component.size()) < options.min_model_images ||
        static_cast<int>(models.size()) >= options.max_models) {
      for (ImageId id : component) {
        failures[id] = "in a part of the view graph of " +
                       std::to_string(component.size()) +
                       " images, apart from the rest";
      }
      continue;
    }
    const std::set<ImageId> members(component.begin(), component.end());
    std::vector<RelativeRotation> edges;
    std::vector<double> focal;
    for (size_t e = 0; e < kept.size(); ++e) {
      if (members.count(kept[e].image1)) {
        edges.push_back(kept[e]);
        focal.push_back(kept_focal[e]);
      }
    }
    ComponentPlacer placer(input, tracks, options, global, callbacks, cameras);
    MapperModel model;
    std::string why;
    if (!placer.Place(component, edges, focal, models.size(), &failures, &model,
                      &why)) {
      // The global steps could not place this part: the incremental mapper
      // gets it, as it would have without --mapper global.
      internal::Note(callbacks, "mapper: global mapper: " + why +
                                    "; the incremental mapper takes these " +
                                    std::to_string(component.size()) +
                                    " images");
      MapperResult part = RunIncrementalMapper(RestrictedTo(input, members),
                                               options, callbacks);
      for (MapperModel& m : part.models) models.push_back(std::move(m));
      for (const auto& [id, reason] : part.unregistered) failures[id] = reason;
      continue;
    }
    for (const auto& [id, camera] : placer.cameras()) cameras[id] = camera;
    models.push_back(std::move(model));
  }
  internal::MergeModels(input, tracks, options, callbacks, &models, &failures);
  internal::FinishMapperResult(input, options, std::move(models),
                               std::move(failures), "", &result);
  return result;
}

}  // namespace vantage
