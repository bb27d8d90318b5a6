#include "tools/inspect/reconstruction_statistics.h"

#include <algorithm>
#include <cstdio>
#include <map>

#include "pipeline/base/median.h"
#include "tools/inspect/histogram_builder.h"

namespace vantage {
namespace {

struct Uncertainty {
  std::optional<double> position_std;
  std::optional<double> rotation_std_deg;
};

std::optional<double> NumberAt(const nlohmann::json& object, const char* key) {
  if (!object.is_object()) return std::nullopt;
  const auto it = object.find(key);
  if (it == object.end() || !it->is_number()) return std::nullopt;
  return it->get<double>();
}

// report.json (pipeline/stages/reconstruct_stage.cc): models[0] is the model
// written at the top of the output folder; its images carry the pose
// standard deviations of the final bundle adjustment.
std::map<std::string, Uncertainty> UncertaintyByName(
    const nlohmann::json& report) {
  std::map<std::string, Uncertainty> out;
  const auto models = report.find("models");
  if (models == report.end() || !models->is_array() || models->empty()) {
    return out;
  }
  const auto images = models->front().find("images");
  if (images == models->front().end() || !images->is_array()) return out;
  for (const nlohmann::json& image : *images) {
    const auto name = image.find("name");
    if (name == image.end() || !name->is_string()) continue;
    out[name->get<std::string>()] = {NumberAt(image, "position_std"),
                                     NumberAt(image, "rotation_std_deg")};
  }
  return out;
}

std::vector<std::pair<std::string, std::string>> NotRegistered(
    const nlohmann::json& report) {
  std::vector<std::pair<std::string, std::string>> out;
  const auto list = report.find("images_not_registered");
  if (list == report.end() || !list->is_array()) return out;
  for (const nlohmann::json& entry : *list) {
    if (!entry.is_object()) continue;
    out.emplace_back(entry.value("name", std::string()),
                     entry.value("reason", std::string()));
  }
  return out;
}

std::string Format(const char* format, double a, double b, double c) {
  char text[160];
  std::snprintf(text, sizeof(text), format, a, b, c);
  return text;
}

std::optional<double> MedianOf(const std::vector<ImageStatistics>& images,
                               std::optional<double> ImageStatistics::*field) {
  std::vector<double> values;
  for (const ImageStatistics& image : images) {
    if (image.*field) values.push_back(*(image.*field));
  }
  if (values.empty()) return std::nullopt;
  return Median(values);
}

void MarkStandOuts(const ReconstructionStatisticsOptions& o,
                   ReconstructionStatistics* s) {
  for (ImageStatistics& image : s->per_image) {
    const double error_limit =
        std::max(o.min_error_px, o.error_ratio * s->median_image_error_px);
    if (image.mean_error_px > error_limit) {
      image.stands_out.push_back(Format(
          "mean reprojection error %.3g px is %.3gx the median %.3g px",
          image.mean_error_px,
          image.mean_error_px / std::max(s->median_image_error_px, 1e-12),
          s->median_image_error_px));
    }
    const double few = o.few_observations_ratio *
                       static_cast<double>(s->median_image_observations);
    if (static_cast<double>(image.observations) < few) {
      image.stands_out.push_back(Format(
          "only %.0f observations, under %.2g of the median %.0f",
          static_cast<double>(image.observations), o.few_observations_ratio,
          static_cast<double>(s->median_image_observations)));
    }
    if (image.position_std && s->median_position_std &&
        *image.position_std > o.uncertainty_ratio * *s->median_position_std) {
      image.stands_out.push_back(Format(
          "position std %.3g is %.3gx the median %.3g", *image.position_std,
          *image.position_std / std::max(*s->median_position_std, 1e-300),
          *s->median_position_std));
    }
    if (image.rotation_std_deg && s->median_rotation_std_deg &&
        *image.rotation_std_deg >
            o.uncertainty_ratio * *s->median_rotation_std_deg) {
      image.stands_out.push_back(
          Format("rotation std %.3g deg is %.3gx the median %.3g deg",
                 *image.rotation_std_deg,
                 *image.rotation_std_deg /
                     std::max(*s->median_rotation_std_deg, 1e-300),
                 *s->median_rotation_std_deg));
    }
  }
}

}  // namespace

ReconstructionStatistics ComputeReconstructionStatistics(
    const Reconstruction& model, const nlohmann::json* report,
    const ReconstructionStatisticsOptions& options) {
  ReconstructionStatistics s;
  s.cameras = model.cameras().size();
  s.images = model.images().size();
  s.registered_images = model.NumRegisteredImages();
  s.points = model.points().size();
  const std::map<std::string, Uncertainty> uncertainty =
      report ? UncertaintyByName(*report)
             : std::map<std::string, Uncertainty>();
  if (report) s.not_registered = NotRegistered(*report);

  std::vector<double> errors, image_errors, image_observations;
  for (const auto& [id, image] : model.images()) {
    if (!image.registered) continue;
    ImageStatistics e;
    e.name = image.name;
    e.image_id = id;
    double sum = 0;
    for (const Observation& obs : image.observations) {
      if (!obs.HasPoint3D()) continue;
      const std::optional<Eigen::Vector2d> r = model.Residual(image, obs);
      if (!r) {
        ++s.behind_camera;
        continue;
      }
      errors.push_back(r->norm());
      sum += r->norm();
      ++e.observations;
    }
    e.mean_error_px = e.observations ? sum / e.observations : 0;
    if (const auto u = uncertainty.find(image.name); u != uncertainty.end()) {
      e.position_std = u->second.position_std;
      e.rotation_std_deg = u->second.rotation_std_deg;
    }
    image_errors.push_back(e.mean_error_px);
    image_observations.push_back(static_cast<double>(e.observations));
    s.per_image.push_back(std::move(e));
  }
  std::sort(s.per_image.begin(), s.per_image.end(),
            [](const ImageStatistics& a, const ImageStatistics& b) {
              return a.name < b.name;
            });
  s.observations = errors.size();
  double sum = 0;
  for (double e : errors) sum += e;
  s.mean_error_px = errors.empty() ? 0 : sum / errors.size();
  s.median_error_px = Median(errors);
  s.mean_point_error_px = model.MeanPointReprojectionError();
  s.median_image_error_px = Median(image_errors);
  s.median_image_observations = static_cast<size_t>(Median(image_observations));
  s.median_position_std = MedianOf(s.per_image, &ImageStatistics::position_std);
  s.median_rotation_std_deg =
      MedianOf(s.per_image, &ImageStatistics::rotation_std_deg);

  std::vector<double> track_lengths;
  track_lengths.reserve(s.points);
  size_t track_total = 0;
  for (const auto& [id, point] : model.points()) {
    track_lengths.push_back(static_cast<double>(point.track.size()));
    track_total += point.track.size();
  }
  s.mean_track_length =
      s.points ? static_cast<double>(track_total) / s.points : 0;
  s.track_length =
      IntegerHistogram(track_lengths, "Track length", "images per point");
  const double p99 = Quantile(errors, 0.99);
  double width = 0;
  for (double w : {0.02, 0.05, 0.1, 0.25, 0.5, 1.0, 2.0, 5.0}) {
    width = w;
    if (w * options.error_bins >= p99) break;
  }
  s.reprojection_error =
      EvenHistogram(errors, 0, width, options.error_bins, "Reprojection error",
                    "pixels (last bin: and more)");
  MarkStandOuts(options, &s);
  return s;
}

}  // namespace vantage
