// One model of the incremental mapper: its reconstruction, which track
// holds which 3D point, and the named steps that grow it. Internal to
// pipeline/ (RunIncrementalMapper drives it).
#pragma once

#include <map>
#include <optional>
#include <set>
#include <unordered_map>

#include "pipeline/sfm/incremental_mapper.h"
#include "pipeline/sfm/track_builder.h"
#include "pipeline/sfm/triangulation.h"

namespace vantage::internal {

// The thresholds one round of initial-pair search asks for.
struct InitialPairLevel {
  int min_inliers = 100;
  double min_angle_deg = 4.0;
  bool allow_risky = false;  // pairs flagged PairRisk may be tried
};

// The strict level, then the relaxed ones, from the mapper options.
std::vector<InitialPairLevel> InitialPairLevels(const MapperOptions& options);

class ModelBuilder {
 public:
  // `images` are the images this model may use (those not in an earlier
  // model). `cameras`, if given, replace the input's starting intrinsics
  // (refined by an earlier model).
  ModelBuilder(const MapperInput& input, const TrackSet& tracks,
               const std::set<ImageId>& images, const MapperOptions& options,
               const std::map<CameraId, Camera>* cameras = nullptr);

  // Tries the best candidate pairs that meet `level`; true once one
  // initialised the model. `how` (if given) says which pair and why.
  bool Initialize(std::string* why_not) {
    return Initialize(InitialPairLevel{options_.init_min_inliers,
                                       options_.init_min_angle_deg, false},
                      why_not);
  }
  bool Initialize(const InitialPairLevel& level, std::string* why_not,
                  std::string* how = nullptr);
  // Starts the model from known poses (a merge): registers the images,
  // triangulates every track they see and adjusts.
  void InitializeFromPoses(const std::map<ImageId, Pose>& poses);
  // Registers the images at the given poses and triangulates every track
  // they see, without adjusting (the global mapper's poses are already
  // adjusted; GrowModel's refinement follows).
  void PlacePoses(const std::map<ImageId, Pose>& poses);
  // Unregistered images seeing at least `min_visible` points of the model,
  // ranked by how well they see it (occupancy of the image) and by how
  // trustworthy their links to registered images are.
  std::vector<ImageId> NextImages(int min_visible) const;
  std::vector<ImageId> NextImages() const {
    return NextImages(options_.registration.min_inliers);
  }
  // Pixels of the image's features whose track has a 3D point: its 2D-3D
  // correspondences.
  std::vector<Eigen::Vector2d> VisiblePoints(ImageId image_id) const;
  bool RegisterImage(ImageId image_id, std::string* why_not) {
    return RegisterImage(image_id, options_.registration, 0, why_not);
  }
  // With other PnP thresholds, and (min_spread > 0) inliers spread over
  // the image as MapperOptions::relaxed_min_spread describes.
  bool RegisterImage(ImageId image_id, const AbsolutePoseOptions& pnp,
                     double min_spread, std::string* why_not);
  size_t TriangulateImage(ImageId image_id);
  void AdjustLocally(ImageId image_id);
  void AdjustGlobally(bool with_covariance);
  // The next AdjustGlobally stops at this relative cost change or below
  // (then at the options' own again): for a model whose poses come from
  // global positioning rather than from its own growth.
  void TightenNextGlobalAdjustment(double function_tolerance) {
    next_global_tolerance_ = function_tolerance;
  }
  // Takes out of the model every image that is the only registered image
  // of its camera when the adjustment left that camera implausible
  // (pipeline/sfm/camera_plausibility.h), its camera back at its prior;
  // `why` gets the reason per image. A camera shared by several images is
  // held by all of them: failing there says more than one image is wrong,
  // which taking images out one by one would not repair. Nothing is taken
  // out if fewer than the smallest model kept would remain. Returns how
  // many.
  size_t DeregisterImplausibleImages(std::map<ImageId, std::string>* why);
  // Moves the points only, poses and intrinsics held: each point is then a
  // 3-parameter problem of its own, solved to its own convergence
  // (AdjustPointsAlone), with no reduced camera system to form.
  void AdjustPoints();
  size_t FilterPoints(const std::set<ImageId>& images);
  size_t Retriangulate();

  const Reconstruction& reconstruction() const { return rec_; }
  Reconstruction& mutable_reconstruction() { return rec_; }
  size_t num_registered() const { return order_.size(); }
  const std::vector<ImageId>& order() const { return order_; }
  const BundleAdjustmentSummary& last_global_ba() const { return last_ba_; }

 private:
  bool InitializeFromPair(const MapperPair& pair, double min_angle_deg,
                          std::string* why_not, std::string* how);
  // Product of risky_pair_weight over the pair's risk flags.
  double PairWeight(const MapperPair& pair) const;
  // Links the features of `track` in the given registered images to a new
  // point if triangulation succeeds; returns whether it did.
  bool TriangulateTrackInto(TrackId track);
  // The track's elements in registered images.
  std::vector<TrackElement> RegisteredElements(TrackId track) const;
  // Adds the point TriangulateTrack found for the track's `elements`.
  void AddTriangulatedPoint(TrackId track,
                            const std::vector<TrackElement>& elements,
                            const TriangulatedPoint& triangulated);
  // Links feature k of the image to its track's point when the point
  // reprojects within the filter gate.
  void ContinueTrack(ImageId image_id, Point2DIdx k, TrackId track);
  void UnlinkObservation(ImageId image_id, Point2DIdx idx);
  // The image's features in a track, and their tracks (image_tracks_).
  const std::vector<std::pair<Point2DIdx, TrackId>>& FeatureTracks(
      ImageId image_id) const;
  BundleAdjustmentOptions BaOptions() const;
  // Cameras whose intrinsics stay fixed: trusted ones, unless refined.
  std::set<CameraId> HeldCameras() const;
  // Whether the camera's focal length is a guess no registered image has
  // adjusted yet (no prior, not given, unused so far).
  bool FocalIsUntouchedGuess(CameraId camera_id) const;
  // PnP over a grid of focal lengths round the guess; sets the camera's
  // focal length to the best one. `at_guess`: PnP at the guess.
  AbsolutePoseResult PoseWithSampledFocal(
      CameraId camera_id, const std::vector<Eigen::Vector2d>& pixels,
      const std::vector<Eigen::Vector3d>& xyz, const AbsolutePoseOptions& pnp,
      AbsolutePoseResult at_guess);
  void Register(ImageId image_id, const Pose& pose);

  const MapperInput& input_;
  const TrackSet& tracks_;
  const MapperOptions& options_;
  std::set<ImageId> allowed_;
  std::unordered_map<ImageId, const MapperImage*> input_image_;
  Reconstruction rec_;
  // Sets track_point_[track], keeping visible_count_ in step.
  void SetTrackPoint(TrackId track, Point3DId point);

  std::vector<Point3DId> track_point_;  // per track, kNoPoint3D if none
  // Per image of the builder, its features that are in a track and the
  // track, in feature order: what tracks_.Find says of each feature,
  // without a hash lookup per feature (re-triangulation visits every
  // feature of every registered image).
  std::unordered_map<ImageId, std::vector<std::pair<Point2DIdx, TrackId>>>
      image_tracks_;
  // Per image, its observations whose track has a point (VisiblePoints'
  // size), kept as points are added and removed.
  std::unordered_map<ImageId, int> visible_count_;
  std::map<CameraId, int> registered_per_camera_;  // registered images
  std::unordered_map<Point3DId, TrackId> point_track_;
  std::vector<ImageId> order_;
  BundleAdjustmentSummary last_ba_;
  double next_global_tolerance_ = 0;  // TightenNextGlobalAdjustment
  // Per image, its verified partners and the weight of each link.
  std::unordered_map<ImageId, std::vector<std::pair<ImageId, double>>> links_;
};

}  // namespace vantage::internal
