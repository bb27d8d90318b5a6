#include "pipeline/sfm/reconstruction_report.h"

#include <algorithm>

#include "ba/diagnosis_json.h"
#include "pipeline/base/median.h"

namespace vantage {

ModelStatistics ComputeModelStatistics(const Reconstruction& rec) {
  ModelStatistics s;
  s.registered_images = rec.NumRegisteredImages();
  s.points = rec.points().size();
  s.observations = rec.NumObservations();
  s.mean_track_length =
      s.points ? static_cast<double>(s.observations) / s.points : 0;
  std::vector<double> errors;
  errors.reserve(s.observations);
  for (const auto& [id, image] : rec.images()) {
    for (const Observation& obs : image.observations) {
      if (auto r = rec.Residual(image, obs)) errors.push_back(r->norm());
    }
  }
  double sum = 0;
  for (double e : errors) sum += e;
  s.mean_reprojection_px = errors.empty() ? 0 : sum / errors.size();
  s.median_reprojection_px = Median(errors);
  return s;
}

nlohmann::json ModelToJson(const MapperModel& model, const MapperInput& input) {
  const Reconstruction& rec = model.reconstruction;
  const ModelStatistics s = ComputeModelStatistics(rec);
  nlohmann::json j;
  j["registered_images"] = s.registered_images;
  j["points"] = s.points;
  j["observations"] = s.observations;
  j["mean_track_length"] = s.mean_track_length;
  j["mean_reprojection_error_px"] = s.mean_reprojection_px;
  j["median_reprojection_error_px"] = s.median_reprojection_px;
  j["sigma_px"] = std::sqrt(std::max(0.0, model.final_ba.sigma2));
  j["origin"] = model.origin;
  j["initial_pair_relaxation"] = model.init_relaxation;
  j["relaxed_registrations"] = model.relaxed_registrations;
  j["merges"] = model.merges;

  nlohmann::json images = nlohmann::json::array();
  for (ImageId id : model.registration_order) {
    const Image& image = rec.image(id);
    int n = 0;
    double sum = 0;
    for (const Observation& obs : image.observations) {
      if (auto r = rec.Residual(image, obs)) {
        sum += r->norm();
        ++n;
      }
    }
    nlohmann::json e;
    e["name"] = image.name;
    e["image_id"] = id;
    e["camera_id"] = image.camera_id;
    e["observations"] = n;
    e["mean_reprojection_error_px"] = n ? sum / n : 0.0;
    const Eigen::Vector3d c = image.pose.Center();
    e["center"] = {c.x(), c.y(), c.z()};
    auto u = model.final_ba.uncertainty.find(id);
    if (u != model.final_ba.uncertainty.end()) {
      e["position_std"] = u->second.position_std;
      e["rotation_std_deg"] = u->second.rotation_std_deg;
    }
    images.push_back(e);
  }
  j["images"] = images;

  nlohmann::json cameras = nlohmann::json::array();
  for (const auto& [id, camera] : rec.cameras()) {
    bool used = false;
    for (const auto& [iid, image] : rec.images()) {
      used = used || image.camera_id == id;
    }
    if (!used) continue;
    nlohmann::json c;
    c["camera_id"] = id;
    c["model"] = ModelInfo(camera.model).name;
    c["width"] = camera.width;
    c["height"] = camera.height;
    c["param_names"] = ModelInfo(camera.model).param_names;
    c["params"] = camera.params;
    if (auto prior = input.cameras.find(id); prior != input.cameras.end()) {
      c["prior_params"] = prior->second.params;
    }
    if (auto known = input.prior_focal_known.find(id);
        known != input.prior_focal_known.end()) {
      c["prior_focal_known"] = known->second;
    }
    cameras.push_back(c);
  }
  j["cameras"] = cameras;
  j["final_bundle_adjustment"] = {
      {"iterations", model.final_ba.iterations},
      {"initial_cost", model.final_ba.initial_cost},
      {"final_cost", model.final_ba.final_cost},
      {"termination", model.final_ba.termination},
      {"seconds", model.final_ba.total_seconds},
      {"backend", model.final_ba.backend},
      {"diagnosis", DiagnosisToJson(model.final_ba.diagnosis)}};
  return j;
}

}  // namespace vantage
