// AdjustPointsAlone (ba/bundle_adjustment.h): every point of a
// reconstruction refined on its own by ba/native/point_refinement.h, on
// the options' threads.
#include <algorithm>
#include <unordered_map>
#include <vector>

#include "ba/bundle_adjustment.h"
#include "ba/native/point_refinement.h"
#include "pipeline/base/error.h"
#include "pipeline/base/parallel_for.h"
#include "pipeline/base/stopwatch.h"

namespace vantage {

PointsAdjustmentSummary AdjustPointsAlone(
    const BundleAdjustmentOptions& options, Reconstruction* reconstruction) {
  const std::string problem = options.Check();
  if (!problem.empty()) throw InputError("bundle adjustment: " + problem);
  const Stopwatch start;
  // What each registered image's observations need, once: its camera and
  // the rotation of its pose.
  struct ImageTerms {
    const Image* image;
    const Camera* camera;
    RotationWithJacobian rotation;
  };
  std::unordered_map<ImageId, ImageTerms> terms;
  for (const auto& [id, image] : reconstruction->images()) {
    if (image.registered) {
      terms[id] = {&image, &reconstruction->camera(image.camera_id),
                   AngleAxisRotation(image.pose.angle_axis())};
    }
  }
  std::vector<Point3D*> points;
  for (auto& [id, point] : reconstruction->mutable_points()) {
    points.push_back(&point);
  }
  const internal::RobustLoss loss(options.loss, options.loss_scale);
  std::vector<internal::PointRefinement> refined(points.size());
  std::vector<size_t> observed(points.size(), 0);
  // Each point writes only its own position and result: the same bits on
  // any thread count.
  ParallelFor(points.size(), std::max(1, options.num_threads), [&](size_t i) {
    Point3D& point = *points[i];
    std::vector<internal::PointObservation> obs;
    for (const TrackElement& el : point.track) {
      const auto t = terms.find(el.image_id);
      if (t == terms.end()) continue;
      const ImageTerms& it = t->second;
      obs.push_back({it.camera->model, it.image->pose.params.data(),
                     &it.rotation, it.camera->params.data(),
                     it.image->observations[el.point2d_idx].xy});
    }
    if (obs.size() < 2) return;
    observed[i] = obs.size();
    refined[i] = internal::RefinePoint(obs, options, loss, &point.xyz);
  });
  PointsAdjustmentSummary out;
  for (size_t i = 0; i < points.size(); ++i) {
    if (observed[i] == 0) continue;
    ++out.points;
    out.observations += observed[i];
    out.iterations += refined[i].iterations;
    out.initial_cost += refined[i].initial_cost;
    out.final_cost += refined[i].final_cost;
  }
  out.seconds = start.Seconds();
  return out;
}

}  // namespace vantage
