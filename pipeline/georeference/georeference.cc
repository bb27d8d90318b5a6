#include "pipeline/georeference/georeference.h"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>

#include "pipeline/base/error.h"
#include "pipeline/georeference/gcp_georeference.h"
#include "pipeline/georeference/robust_similarity.h"
#include "pipeline/sfm/model_alignment.h"

namespace vantage {
namespace {

// The mean of the positions, latitude and longitude rounded to 1e-6
// degrees (0.1 m) and the height to 0.1 m, so the stated origin reads as
// given: any origin near the site serves, the frame is exact everywhere.
GeodeticPoint RoundedMean(const std::vector<GeodeticPoint>& points) {
  GeodeticPoint mean;
  for (const GeodeticPoint& p : points) {
    mean.latitude_deg += p.latitude_deg;
    mean.longitude_deg += p.longitude_deg;
    mean.height_m += p.height_m;
  }
  const double n = static_cast<double>(points.size());
  mean.latitude_deg = std::round(mean.latitude_deg / n * 1e6) / 1e6;
  mean.longitude_deg = std::round(mean.longitude_deg / n * 1e6) / 1e6;
  mean.height_m = std::round(mean.height_m / n * 10) / 10;
  return mean;
}

nlohmann::json OriginJson(const LocalFrame& frame) {
  const GeodeticPoint& o = frame.origin();
  return {{"latitude_deg", o.latitude_deg},
          {"longitude_deg", o.longitude_deg},
          {"height_m", o.height_m}};
}

void PrepareGcps(const GeoreferenceOptions& options,
                 const GeoreferenceImages& images, PreparedGeoreference* out) {
  const GcpList list = ReadGcpList(options.gcp_file);
  const CrsToWgs84 to_wgs84(list.crs, options.gcp_file + ":1");
  out->gcp_crs_name = to_wgs84.name();
  const std::set<std::string> names(images.names.begin(), images.names.end());
  std::set<std::string> checks_found;
  std::vector<GeodeticPoint> geodetic;
  int usable_controls = 0;
  for (const GroundControlPoint& p : list.points) {
    PreparedGcp g;
    g.name = p.name;
    g.check = options.gcp_checks.count(p.name) > 0;
    if (g.check) checks_found.insert(p.name);
    g.geodetic = to_wgs84.Convert(p.geo);
    if (!std::isfinite(g.geodetic.latitude_deg) ||
        !std::isfinite(g.geodetic.longitude_deg) ||
        std::abs(g.geodetic.latitude_deg) > 90) {
      throw InputError(options.gcp_file + ":" + std::to_string(p.line) + ": '" +
                       p.name + "' is outside " + to_wgs84.name() +
                       "'s area of use");
    }
    std::set<std::string> seen_in;
    for (const GcpObservation& o : p.observations) {
      if (!names.count(o.image_name)) {
        throw InputError(options.gcp_file + ":" + std::to_string(o.line) +
                         ": image '" + o.image_name + "' is not in " +
                         images.folder);
      }
      seen_in.insert(o.image_name);
    }
    g.observations = p.observations;
    if (!g.check && seen_in.size() >= 2) ++usable_controls;
    geodetic.push_back(g.geodetic);
    out->gcps.push_back(std::move(g));
  }
  for (const std::string& name : options.gcp_checks) {
    if (!checks_found.count(name)) {
      throw InputError("--gcp-check: '" + name + "' is not a point of " +
                       options.gcp_file);
    }
  }
  if (usable_controls < 3) {
    throw InputError(options.gcp_file + ": " + std::to_string(usable_controls) +
                     " usable control point(s) (each marked in two or more "
                     "images, not a check point); three are needed");
  }
  out->frame.emplace(RoundedMean(geodetic));
  for (PreparedGcp& g : out->gcps) g.enu = out->frame->ToEnu(g.geodetic);
}

void PrepareGps(const GeoreferenceImages& images, PreparedGeoreference* out) {
  out->images_with_gps = static_cast<int>(images.gps.size());
  out->images_without_gps_altitude = images.gps_without_altitude;
  if (images.gps.size() < 3) {
    throw InputError(
        images.folder +
        ": --georeference gps: " + std::to_string(images.gps.size()) + " of " +
        std::to_string(images.names.size()) +
        " images carry an EXIF GPS position with altitude; three are needed" +
        (images.gps_without_altitude > 0
             ? " (" + std::to_string(images.gps_without_altitude) +
                   " more have no altitude)"
             : std::string()));
  }
  std::vector<GeodeticPoint> fixes;
  for (const auto& [name, p] : images.gps) fixes.push_back(p);
  out->frame.emplace(RoundedMean(fixes));
  for (const auto& [name, p] : images.gps) {
    out->gps_enu[name] = out->frame->ToEnu(p);
  }
}

// The model's up direction from its cameras, for photos held level: the
// cameras' right (x) axes are then horizontal, so up is the direction most
// perpendicular to all of them (OpenSfM's "horizontal" orientation prior),
// signed towards the images' up (-y). Nullopt when the right axes do not
// share one perpendicular: level photos keep them within ~10 degrees of
// horizontal (sin^2 10 deg = 0.03), so the least eigenvalue must stay
// below a tenth of the middle one.
std::optional<Eigen::Vector3d> UpFromLevelCameras(const Reconstruction& model) {
  Eigen::Matrix3d m = Eigen::Matrix3d::Zero();
  Eigen::Vector3d image_up = Eigen::Vector3d::Zero();
  for (const auto& [id, image] : model.images()) {
    if (!image.registered) continue;
    const Eigen::Matrix3d r = image.pose.Rotation();  // rows: camera axes
    const Eigen::Vector3d right = r.row(0).transpose();
    m += right * right.transpose();
    image_up -= r.row(1).transpose();
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(m);
  if (!(eig.eigenvalues()(0) < 0.1 * eig.eigenvalues()(1))) return std::nullopt;
  Eigen::Vector3d up = eig.eigenvectors().col(0);
  if (up.dot(image_up) < 0) up = -up;
  return up;
}

// A fit to fixes nearly on one line leaves its roll about the line to the
// GPS noise: turn it about the line (through the fixes' centroid) so that
// the cameras' up maps to the local vertical.
bool LevelAboutLine(const Reconstruction& model,
                    const std::vector<Eigen::Vector3d>& fixes,
                    RobustSimilarity* fit) {
  const std::optional<Eigen::Vector3d> up_model = UpFromLevelCameras(model);
  if (!up_model) return false;
  const Eigen::Vector3d d = fit->line_direction.normalized();
  const Eigen::Vector3d a = fit->model_to_measured.rotation * *up_model;
  const Eigen::Vector3d z = Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d a_p = a - a.dot(d) * d;
  const Eigen::Vector3d z_p = z - z.dot(d) * d;
  const double angle = std::atan2(d.dot(a_p.cross(z_p)), a_p.dot(z_p));
  const Eigen::Matrix3d q = Eigen::AngleAxisd(angle, d).toRotationMatrix();
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  int n = 0;
  for (size_t i = 0; i < fixes.size(); ++i) {
    if (!fit->inlier[i]) continue;
    centroid += fixes[i];
    ++n;
  }
  centroid /= n;
  Similarity3& s = fit->model_to_measured;
  s.rotation = q * s.rotation;
  s.translation = centroid + q * (s.translation - centroid);
  return true;
}

nlohmann::json GeoreferenceByGps(const PreparedGeoreference& prepared,
                                 Reconstruction* model) {
  std::vector<std::string> names;
  std::vector<Eigen::Vector3d> centres, fixes;
  for (const auto& [id, image] : model->images()) {
    if (!image.registered) continue;
    const auto it = prepared.gps_enu.find(image.name);
    if (it == prepared.gps_enu.end()) continue;
    names.push_back(image.name);
    centres.push_back(image.pose.Center());
    fixes.push_back(it->second);
  }
  RobustSimilarityOptions options;
  options.inlier_threshold_m = prepared.options.gps_inlier_m;
  options.seed = prepared.options.seed;
  options.allow_on_a_line = true;
  RobustSimilarity fit = FitRobustSimilarity(centres, fixes, options);
  std::string roll = "the GPS fixes";
  if (fit.found && fit.on_a_line) {
    if (LevelAboutLine(*model, fixes, &fit)) {
      RescoreSimilarity(centres, fixes, &fit);
      roll = "the cameras held level (the fixes lie nearly on one line)";
    } else {
      fit.found = false;
      fit.why = "the agreeing fixes lie nearly on one line (" +
                std::to_string(fit.spread_across_line_m) +
                " m RMS across it) and the cameras are not held level: the "
                "rotation about the line is undetermined";
    }
  }
  if (!fit.found) {
    throw InputError(
        "--georeference gps: the model's " + std::to_string(names.size()) +
        " registered images with GPS cannot place it: " + fit.why +
        " (the workspace keeps the features and matches: run again without "
        "--georeference for the model in its own frame)");
  }
  ApplySimilarity(fit.model_to_measured, model);
  nlohmann::json images = nlohmann::json::array();
  for (size_t i = 0; i < names.size(); ++i) {
    const Eigen::Vector3d d =
        fit.model_to_measured.Apply(centres[i]) - fixes[i];
    images.push_back({{"name", names[i]},
                      {"inlier", static_cast<bool>(fit.inlier[i])},
                      {"residual_m", fit.residual_m[i]},
                      {"residual_enu_m", {d.x(), d.y(), d.z()}}});
  }
  return {
      {"images_with_gps", prepared.images_with_gps},
      {"images_with_gps_but_no_altitude", prepared.images_without_gps_altitude},
      {"registered_with_gps", static_cast<int>(names.size())},
      {"inlier_threshold_m", prepared.options.gps_inlier_m},
      {"inliers", fit.inliers},
      {"rms_m", fit.rms_m},
      {"horizontal_rms_m", fit.horizontal_rms_m},
      {"vertical_rms_m", fit.vertical_rms_m},
      {"metres_per_model_unit", fit.model_to_measured.scale},
      {"spread_across_line_m", fit.spread_across_line_m},
      {"roll_about_the_line_from", roll},
      {"images", images}};
}

}  // namespace

const char* ToString(GeoreferenceMethod m) {
  switch (m) {
    case GeoreferenceMethod::kNone:
      return "none";
    case GeoreferenceMethod::kGps:
      return "gps";
    case GeoreferenceMethod::kGcp:
      return "gcp";
  }
  return "none";
}

std::string GeoreferenceOptions::Check() const {
  if (method == GeoreferenceMethod::kGcp && gcp_file.empty()) {
    return "--gcp: no file given";
  }
  if (method != GeoreferenceMethod::kGcp && !gcp_checks.empty()) {
    return "--gcp-check needs --gcp";
  }
  if (!(gps_inlier_m > 0)) return "--gps-inlier-m must be positive";
  if (!(gcp_inlier_m > 0)) return "--gcp-inlier-m must be positive";
  if (!(gcp_sigma_m > 0)) return "--gcp-sigma must be positive";
  if (method == GeoreferenceMethod::kNone && !crs.empty()) {
    return "--crs needs --georeference gps or --gcp";
  }
  return "";
}

PreparedGeoreference PrepareGeoreference(const GeoreferenceOptions& options,
                                         const GeoreferenceImages& images) {
  if (std::string why = options.Check(); !why.empty()) throw InputError(why);
  PreparedGeoreference out;
  out.options = options;
  if (options.method == GeoreferenceMethod::kNone) return out;
  if (options.method == GeoreferenceMethod::kGcp) {
    PrepareGcps(options, images, &out);
  } else {
    PrepareGps(images, &out);
  }
  out.crs = options.crs.empty()
                ? ProjectedCrs::UtmAt(out.frame->origin())
                : ProjectedCrs::FromDefinition(options.crs, "--crs");
  return out;
}

nlohmann::json Georeference(const PreparedGeoreference& prepared,
                            Reconstruction* model) {
  nlohmann::json j;
  j["method"] = ToString(prepared.options.method);
  if (prepared.options.method == GeoreferenceMethod::kNone) return j;
  j["frame"] = "local east-north-up (x east, y north, z up), metres";
  j["origin"] = OriginJson(*prepared.frame);
  j["heights"] =
      "WGS84 ellipsoidal, as given (EXIF altitudes are above sea level: "
      "they differ by the geoid undulation, a constant offset here)";
  j["crs"] = {{"definition", prepared.crs->definition()},
              {"name", prepared.crs->name()}};
  if (prepared.options.method == GeoreferenceMethod::kGps) {
    j["gps"] = GeoreferenceByGps(prepared, model);
  } else {
    j["gcp"] = georeference_internal::GeoreferenceByGcps(prepared, model);
  }
  return j;
}

}  // namespace vantage
