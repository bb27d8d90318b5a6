// One model of the incremental mapper: its reconstruction, which track
// holds which 3D point, and the named steps that grow it. Internal to
// pipeline/ (RunIncrementalMapper drives it).
#pragma once

#include <optional>
#include <set>
#include <unordered_map>

#include "pipeline/incremental_mapper.h"
#include "pipeline/track_builder.h"

namespace vantage::internal {

class ModelBuilder {
 public:
  // `images` are the images this model may use (those not in an earlier
  // model).
  ModelBuilder(const MapperInput& input, const TrackSet& tracks,
               const std::set<ImageId>& images, const MapperOptions& options);

  // Tries the best candidate pairs; true once one initialised the model.
  bool Initialize(std::string* why_not);
  // Unregistered images ranked by how well they see the model.
  std::vector<ImageId> NextImages() const;
  // Pixels of the image's features whose track has a 3D point: its 2D-3D
  // correspondences.
  std::vector<Eigen::Vector2d> VisiblePoints(ImageId image_id) const;
  bool RegisterImage(ImageId image_id, std::string* why_not);
  size_t TriangulateImage(ImageId image_id);
  void AdjustLocally(ImageId image_id);
  void AdjustGlobally(bool with_covariance);
  size_t FilterPoints(const std::set<ImageId>& images);
  size_t Retriangulate();

  const Reconstruction& reconstruction() const { return rec_; }
  Reconstruction& mutable_reconstruction() { return rec_; }
  size_t num_registered() const { return order_.size(); }
  const std::vector<ImageId>& order() const { return order_; }
  const BundleAdjustmentSummary& last_global_ba() const { return last_ba_; }

 private:
  bool InitializeFromPair(const MapperPair& pair, std::string* why_not);
  // Links the features of `track` in the given registered images to a new
  // point if triangulation succeeds; returns whether it did.
  bool TriangulateTrackInto(TrackId track);
  void UnlinkObservation(ImageId image_id, Point2DIdx idx);
  BundleAdjustmentOptions BaOptions() const;
  // Cameras whose intrinsics stay fixed: trusted ones, unless refined.
  std::set<CameraId> HeldCameras() const;
  void Register(ImageId image_id, const Pose& pose);

  const MapperInput& input_;
  const TrackSet& tracks_;
  const MapperOptions& options_;
  std::set<ImageId> allowed_;
  std::unordered_map<ImageId, const MapperImage*> input_image_;
  Reconstruction rec_;
  std::vector<Point3DId> track_point_;  // per track, kNoPoint3D if none
  std::unordered_map<Point3DId, TrackId> point_track_;
  std::vector<ImageId> order_;
  BundleAdjustmentSummary last_ba_;
};

}  // namespace vantage::internal
