#include "pipeline/sfm/reconstruction_report.h"

#include <algorithm>
#include <cmath>
#include <map>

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
  s.mean_point_reprojection_px = rec.MeanPointReprojectionError();
  return s;
}

namespace {

nlohmann::json AgreementStats(std::vector<double> angles) {
  nlohmann::json j;
  j["count"] = angles.size();
  if (angles.empty()) return j;
  std::sort(angles.begin(), angles.end());
  j["median_deg"] = angles[angles.size() / 2];
  j["p95_deg"] = angles[std::min(angles.size() - 1, angles.size() * 95 / 100)];
  j["max_deg"] = angles.back();
  return j;
}

}  // namespace

nlohmann::json PairRotationAgreement(const Reconstruction& rec,
                                     const MapperInput& input) {
  // Rank of each image in name order among all the folder's images.
  std::vector<std::pair<std::string, ImageId>> by_name;
  for (const MapperImage& image : input.images) {
    by_name.emplace_back(image.name, image.image_id);
  }
  std::sort(by_name.begin(), by_name.end());
  std::map<ImageId, size_t> rank;
  for (size_t i = 0; i < by_name.size(); ++i) rank[by_name[i].second] = i;
  const size_t half = by_name.size() / 2;
  std::vector<double> all, loop, chained;
  for (const MapperPair& pair : input.pairs) {
    if (!IsVerified(pair.geometry.type) || !pair.geometry.has_relative_pose) {
      continue;
    }
    auto a = rec.images().find(pair.image_id1);
    auto b = rec.images().find(pair.image_id2);
    if (a == rec.images().end() || b == rec.images().end() ||
        !a->second.registered || !b->second.registered) {
      continue;
    }
    const Eigen::Matrix3d model_relative =
        b->second.pose.Rotation() * a->second.pose.Rotation().transpose();
    const Eigen::Matrix3d residual =
        model_relative.transpose() * pair.geometry.R;
    const double c = std::clamp((residual.trace() - 1) / 2, -1.0, 1.0);
    const double angle = std::acos(c) * 180.0 / M_PI;
    // Chained pairs (track closure) are summed apart: their rotations come
    // from tracks across wide baselines, less accurate than matched pairs'
    // (bonsai: 0.36 against 0.14 degrees median), and would blur what the
    // matched pairs say about the model.
    if (pair.geometry.risks & kRiskChained) {
      chained.push_back(angle);
      continue;
    }
    all.push_back(angle);
    const size_t ra = rank[pair.image_id1], rb = rank[pair.image_id2];
    if ((ra > rb ? ra - rb : rb - ra) > half) loop.push_back(angle);
  }
  nlohmann::json j;
  j["all_pairs"] = AgreementStats(all);
  j["loop_pairs"] = AgreementStats(loop);
  if (!chained.empty()) j["chained_pairs"] = AgreementStats(chained);
  return j;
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
  j["mean_point_reprojection_error_px"] = s.mean_point_reprojection_px;
  j["sigma_px"] = std::sqrt(std::max(0.0, model.final_ba.sigma2));
  j["origin"] = model.origin;
  j["initial_pair_relaxation"] = model.init_relaxation;
  j["relaxed_registrations"] = model.relaxed_registrations;
  j["merges"] = model.merges;
  j["pair_rotation_agreement"] = PairRotationAgreement(rec, input);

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
