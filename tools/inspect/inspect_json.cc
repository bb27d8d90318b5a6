// InspectReportToJson: every number of the report, keys in snake_case,
// lengths in the cloud's units, errors in pixels, angles in degrees.
#include "tools/inspect/inspect_report.h"

namespace vantage {
namespace {

using nlohmann::json;

json Vector(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

json HistogramJson(const Histogram& h) {
  return {{"title", h.title},
          {"x_label", h.x_label},
          {"edges", h.edges},
          {"counts", h.counts}};
}

template <typename T>
json Optional(const std::optional<T>& value) {
  return value ? json(*value) : json(nullptr);
}

json CloudJson(const CloudStatistics& s) {
  return {
      {"points", s.points},
      {"bounding_box", {{"min", Vector(s.min)}, {"max", Vector(s.max)}}},
      {"size", Vector(s.size)},
      {"diagonal", s.diagonal},
      {"centroid", Vector(s.centroid)},
      {"has_colour", s.has_colour},
      {"mean_colour", s.has_colour ? Vector(s.mean_colour) : json(nullptr)},
      {"spacing",
       {{"definition", "distance from each point to its nearest other point"},
        {"median", s.median_spacing},
        {"mean", s.mean_spacing},
        {"p90", s.p90_spacing},
        {"histogram", HistogramJson(s.spacing_histogram)}}},
      {"outliers",
       {{"definition",
         "mean distance to the k nearest neighbours above the cloud's mean "
         "of it plus std_ratio standard deviations (PCL's statistical "
         "outlier removal) and above min_score_ratio times its median"},
        {"k", s.outlier_k},
        {"std_ratio", s.outlier_std_ratio},
        {"median_score", s.median_outlier_score},
        {"min_score_ratio", s.min_score_ratio},
        {"threshold", s.outlier_threshold},
        {"count", s.outliers},
        {"share", s.outlier_share}}},
      {"density",
       {{"definition", "other points within radius of each point"},
        {"radius", s.density_radius},
        {"median", s.median_density},
        {"histogram", HistogramJson(s.density_histogram)}}},
  };
}

json ModelJson(const ReconstructionStatistics& s) {
  json images = json::array();
  for (const ImageStatistics& image : s.per_image) {
    images.push_back({{"name", image.name},
                      {"image_id", image.image_id},
                      {"observations", image.observations},
                      {"mean_reprojection_error_px", image.mean_error_px},
                      {"position_std", Optional(image.position_std)},
                      {"rotation_std_deg", Optional(image.rotation_std_deg)},
                      {"stands_out", image.stands_out}});
  }
  json stand_out = json::array();
  for (const ImageStatistics& image : s.per_image) {
    if (!image.stands_out.empty()) {
      stand_out.push_back({{"name", image.name}, {"why", image.stands_out}});
    }
  }
  json not_registered = json::array();
  for (const auto& [name, reason] : s.not_registered) {
    not_registered.push_back({{"name", name}, {"reason", reason}});
  }
  return {
      {"cameras", s.cameras},
      {"images", s.images},
      {"registered_images", s.registered_images},
      {"points", s.points},
      {"observations", s.observations},
      {"observations_behind_camera", s.behind_camera},
      {"mean_track_length", s.mean_track_length},
      {"mean_reprojection_error_px", s.mean_error_px},
      {"median_reprojection_error_px", s.median_error_px},
      {"mean_point_reprojection_error_px", s.mean_point_error_px},
      {"median_image_error_px", s.median_image_error_px},
      {"median_image_observations", s.median_image_observations},
      {"median_position_std", Optional(s.median_position_std)},
      {"median_rotation_std_deg", Optional(s.median_rotation_std_deg)},
      {"per_image", images},
      {"stand_out", stand_out},
      {"not_registered", not_registered},
      {"track_length_histogram", HistogramJson(s.track_length)},
      {"reprojection_error_histogram", HistogramJson(s.reprojection_error)}};
}

json DistancesJson(const DistanceSummary& d) {
  return {{"points", d.points},
          {"mean", d.mean},
          {"median", d.median},
          {"p90", d.p90},
          {"max", d.max}};
}

json ComparisonJson(const CloudComparison& c, const std::string& other) {
  json j = {{"other", other},
            {"alignment", CloudAlignmentName(c.alignment)},
            {"units", "OTHER's"},
            {"path_to_other", DistancesJson(c.path_to_other)},
            {"other_to_path", DistancesJson(c.other_to_path)}};
  if (c.cameras) {
    json sim = json::array();
    for (int r = 0; r < 4; ++r) {
      sim.push_back({c.cameras->similarity(r, 0), c.cameras->similarity(r, 1),
                     c.cameras->similarity(r, 2), c.cameras->similarity(r, 3)});
    }
    j["camera_alignment"] = {
        {"matched_images", c.cameras->matched_images},
        {"scale", c.cameras->scale},
        {"similarity", sim},
        {"median_position_difference", c.cameras->median_position},
        {"max_position_difference", c.cameras->max_position},
        {"median_rotation_difference_deg", c.cameras->median_rotation_deg},
        {"max_rotation_difference_deg", c.cameras->max_rotation_deg}};
  }
  return j;
}

}  // namespace

nlohmann::json InspectReportToJson(const InspectReport& report) {
  json j = {{"path", report.path},
            {"kind", report.model ? "reconstruction" : "cloud"},
            {"frame", report.frame},
            {"units", report.units},
            {"cloud", CloudJson(report.cloud)},
            {"load_seconds", report.load_seconds},
            {"seconds", report.seconds}};
  if (report.model) {
    j["model_dir"] = report.model_dir;
    j["report_json"] =
        report.report_path.empty() ? json(nullptr) : json(report.report_path);
    j["reconstruction"] = ModelJson(*report.model);
  }
  if (report.comparison) {
    j["comparison"] = ComparisonJson(*report.comparison, report.other_path);
  }
  return j;
}

}  // namespace vantage
