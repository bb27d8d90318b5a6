#include "pipeline/georeference/gcp_georeference.h"

#include <algorithm>
#include <cmath>
#include <map>

#include "pipeline/base/error.h"
#include "pipeline/georeference/robust_similarity.h"
#include "pipeline/model/camera_model.h"
#include "pipeline/sfm/model_alignment.h"
#include "pipeline/sfm/triangulation.h"

namespace vantage::georeference_internal {
namespace {

// A GCP's marked pixels in the model's registered images.
struct MarkedGcp {
  const PreparedGcp* gcp = nullptr;
  std::vector<std::pair<ImageId, Eigen::Vector2d>> marks;
};

std::map<std::string, ImageId> RegisteredByName(const Reconstruction& model) {
  std::map<std::string, ImageId> out;
  for (const auto& [id, image] : model.images()) {
    if (image.registered) out[image.name] = id;
  }
  return out;
}

// DLT from the marks; nullopt with fewer than two marks, a degenerate
// system or the point behind a camera.
std::optional<Eigen::Vector3d> Triangulate(const Reconstruction& model,
                                           const MarkedGcp& g) {
  if (g.marks.size() < 2) return std::nullopt;
  std::vector<const Pose*> poses;
  std::vector<Eigen::Vector2d> normalized;
  for (const auto& [id, pixel] : g.marks) {
    const Image& image = model.image(id);
    const Camera& camera = model.camera(image.camera_id);
    poses.push_back(&image.pose);
    normalized.push_back(
        PixelToNormalized(camera.model, camera.params.data(), pixel));
  }
  const auto xyz = TriangulateDlt(poses, normalized);
  if (!xyz) return std::nullopt;
  for (const auto& [id, pixel] : g.marks) {
    if (!model.Project(model.image(id), *xyz)) return std::nullopt;
  }
  return xyz;
}

// RMS of the marks' reprojection errors, pixels.
double ReprojectionRmsPx(const Reconstruction& model, const MarkedGcp& g,
                         const Eigen::Vector3d& xyz) {
  double sum = 0;
  int n = 0;
  for (const auto& [id, pixel] : g.marks) {
    if (const auto p = model.Project(model.image(id), xyz)) {
      sum += (*p - pixel).squaredNorm();
      ++n;
    }
  }
  return n > 0 ? std::sqrt(sum / n) : NAN;
}

nlohmann::json Vec(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

nlohmann::json PointJson(const MarkedGcp& g, const Eigen::Vector3d& xyz,
                         double reprojection_px) {
  const Eigen::Vector3d d = xyz - g.gcp->enu;
  return {{"name", g.gcp->name},
          {"images", static_cast<int>(g.marks.size())},
          {"residual_m", d.norm()},
          {"residual_enu_m", Vec(d)},
          {"horizontal_m", d.head<2>().norm()},
          {"vertical_m", std::abs(d.z())},
          {"reprojection_rms_px", reprojection_px}};
}

double Rms(const std::vector<double>& v) {
  if (v.empty()) return 0;
  double s = 0;
  for (double x : v) s += x * x;
  return std::sqrt(s / v.size());
}

}  // namespace

nlohmann::json GeoreferenceByGcps(const PreparedGeoreference& prepared,
                                  Reconstruction* model) {
  const GeoreferenceOptions& options = prepared.options;
  const std::map<std::string, ImageId> registered = RegisteredByName(*model);
  std::vector<MarkedGcp> marked;
  for (const PreparedGcp& gcp : prepared.gcps) {
    MarkedGcp g;
    g.gcp = &gcp;
    for (const GcpObservation& o : gcp.observations) {
      const auto it = registered.find(o.image_name);
      if (it != registered.end()) g.marks.emplace_back(it->second, o.pixel);
    }
    marked.push_back(std::move(g));
  }

  // 1. Triangulated in the model's frame; the control points among them
  //    fit the similarity.
  std::vector<size_t> controls;  // into `marked`
  std::vector<Eigen::Vector3d> model_xyz, surveyed;
  std::string not_usable;
  std::map<size_t, Eigen::Vector3d> triangulated;
  for (size_t i = 0; i < marked.size(); ++i) {
    const auto xyz = Triangulate(*model, marked[i]);
    if (xyz) triangulated[i] = *xyz;
    if (marked[i].gcp->check) continue;
    if (!xyz) {
      not_usable += (not_usable.empty() ? "" : ", ") + marked[i].gcp->name +
                    " (" + std::to_string(marked[i].marks.size()) +
                    " registered image(s))";
      continue;
    }
    controls.push_back(i);
    model_xyz.push_back(*xyz);
    surveyed.push_back(marked[i].gcp->enu);
  }
  if (controls.size() < 3) {
    throw InputError(options.gcp_file + ": only " +
                     std::to_string(controls.size()) +
                     " control point(s) could be triangulated from the "
                     "registered images; three are needed" +
                     (not_usable.empty() ? "" : "; not usable: " + not_usable));
  }
  // The model's drift before any control grows with the site: up to ~1%
  // of its extent for an unconstrained SfM model, so the threshold is at
  // least 2% of the control points' extent (a 500 m survey: 10 m); gross
  // errors (a wrong coordinate, a mark on another object) stay above it.
  double extent = 0;
  for (const Eigen::Vector3d& a : surveyed) {
    for (const Eigen::Vector3d& b : surveyed)
      extent = std::max(extent, (a - b).norm());
  }
  const double threshold = std::max(options.gcp_inlier_m, 0.02 * extent);
  RobustSimilarityOptions ransac;
  ransac.inlier_threshold_m = threshold;
  ransac.seed = options.seed;
  const RobustSimilarity fit = FitRobustSimilarity(model_xyz, surveyed, ransac);
  if (!fit.found) {
    throw InputError(
        options.gcp_file + ": the " + std::to_string(controls.size()) +
        " triangulated control points cannot place the model: " + fit.why);
  }

  // 2. The whole model moved, and adjusted once more with the inlying
  //    control points in it: their marks as observations, their surveyed
  //    positions as priors. On a copy, so that the GCPs stay out of the
  //    model's points and features.
  Reconstruction adjusted = *model;
  ApplySimilarity(fit.model_to_measured, &adjusted);
  BundleAdjustmentConfig config;
  config.gauge = GaugeFixing::kNone;  // the priors hold it
  std::map<size_t, Point3DId> gcp_point;
  for (size_t c = 0; c < controls.size(); ++c) {
    if (!fit.inlier[c]) continue;
    const MarkedGcp& g = marked[controls[c]];
    Point3D p;
    p.xyz = fit.model_to_measured.Apply(model_xyz[c]);
    const Point3DId id = adjusted.AddPoint(p);
    for (const auto& [image_id, pixel] : g.marks) {
      adjusted.AddObservation(image_id, pixel, id);
    }
    config.point_priors[id] = {g.gcp->enu, options.gcp_sigma_m};
    gcp_point[controls[c]] = id;
  }
  BundleAdjustmentOptions ba;
  ba.backend = BaBackend::kCeres;
  ba.refine_intrinsics = options.refine_intrinsics;
  ba.loss_scale = options.loss_scale_px;
  ba.num_threads = options.threads;
  ba.max_iterations = 100;
  ba.function_tolerance = 1e-8;
  ba.diagnose = false;
  const BundleAdjustmentSummary summary = AdjustBundle(config, ba, &adjusted);
  if (!summary.usable) {
    throw InputError(options.gcp_file +
                     ": the adjustment with the control "
                     "points failed (" +
                     summary.termination + ")");
  }

  // 3. Residuals: control points as adjusted, check points triangulated
  //    again in the adjusted model, rejected control points too.
  nlohmann::json control = nlohmann::json::array();
  nlohmann::json check = nlohmann::json::array();
  nlohmann::json rejected = nlohmann::json::array();
  nlohmann::json unusable = nlohmann::json::array();
  std::vector<double> control_res, check_res;
  for (size_t i = 0; i < marked.size(); ++i) {
    const MarkedGcp& g = marked[i];
    if (const auto it = gcp_point.find(i); it != gcp_point.end()) {
      const Eigen::Vector3d xyz = adjusted.point(it->second).xyz;
      control.push_back(PointJson(g, xyz, ReprojectionRmsPx(adjusted, g, xyz)));
      control_res.push_back((xyz - g.gcp->enu).norm());
      continue;
    }
    const auto xyz = Triangulate(adjusted, g);
    if (!xyz) {
      unusable.push_back({{"name", g.gcp->name},
                          {"check", g.gcp->check},
                          {"images", static_cast<int>(g.marks.size())}});
      continue;
    }
    nlohmann::json j = PointJson(g, *xyz, ReprojectionRmsPx(adjusted, g, *xyz));
    if (g.gcp->check) {
      check.push_back(j);
      check_res.push_back((*xyz - g.gcp->enu).norm());
    } else {
      rejected.push_back(j);
    }
  }
  // The adjusted model without the GCPs: cameras, poses and points copied
  // back by id.
  for (auto& [id, camera] : model->mutable_cameras()) {
    camera.params = adjusted.camera(id).params;
  }
  for (auto& [id, image] : model->mutable_images()) {
    image.pose = adjusted.image(id).pose;
  }
  for (auto& [id, point] : model->mutable_points()) {
    point.xyz = adjusted.point(id).xyz;
    // Each point's mean reprojection error (Point3D::error) at its new
    // place, as the mapper leaves it.
    double sum = 0;
    int n = 0;
    for (const TrackElement& el : point.track) {
      const Image& image = model->image(el.image_id);
      if (const auto r =
              model->Residual(image, image.observations[el.point2d_idx])) {
        sum += r->norm();
        ++n;
      }
    }
    point.error = n > 0 ? sum / n : -1;
  }
  return {{"file", options.gcp_file},
          {"file_crs", prepared.gcp_crs_name},
          {"sigma_m", options.gcp_sigma_m},
          {"inlier_threshold_m", threshold},
          {"control_extent_m", extent},
          {"similarity_inliers", fit.inliers},
          {"similarity_rms_m", fit.rms_m},
          {"adjustment",
           {{"backend", summary.backend},
            {"iterations", summary.iterations},
            {"termination", summary.termination},
            {"initial_rms_px", summary.initial_rms_px},
            {"final_rms_px", summary.final_rms_px}}},
          {"control_points", control},
          {"control_rms_m", Rms(control_res)},
          {"check_points", check},
          {"check_rms_m", Rms(check_res)},
          {"rejected_control_points", rejected},
          {"not_triangulated", unusable}};
}

}  // namespace vantage::georeference_internal
