#include "pipeline/georeference/georeference_outputs.h"

#include <cstdio>

#include "io/files/atomic_write.h"
#include "io/ply/ply_io.h"

namespace vantage {
namespace {

nlohmann::json Vec(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

}  // namespace

void WriteGeoreferenceOutputs(const PreparedGeoreference& prepared,
                              const Reconstruction& model,
                              const std::string& dir) {
  if (!prepared.frame || !prepared.crs) return;
  const LocalFrame& frame = *prepared.frame;
  const ProjectedCrs& crs = *prepared.crs;
  const GeodeticPoint& o = frame.origin();

  std::vector<Eigen::Vector3d> xyz;
  std::vector<std::array<uint8_t, 3>> rgb;
  xyz.reserve(model.points().size());
  rgb.reserve(model.points().size());
  for (const auto& [id, point] : model.points()) {
    xyz.push_back(crs.FromGeodetic(frame.ToGeodetic(point.xyz)));
    rgb.push_back(point.color);
  }
  char origin[160];
  std::snprintf(origin, sizeof(origin),
                "local ENU origin latitude %.7f longitude %.7f height %.3f "
                "(WGS84)",
                o.latitude_deg, o.longitude_deg, o.height_m);
  WriteDoublePly(
      xyz, rgb,
      {"crs " + crs.definition() + " (" + crs.name() + ")",
       "units metre: x easting, y northing, z WGS84 ellipsoidal height",
       "coordinates double: absolute, no offset", origin,
       "wkt in crs.wkt and points_projected.prj"},
      dir + "/" + kProjectedPlyName);
  WriteFileAtomically(dir + "/crs.wkt", crs.wkt2() + "\n");
  WriteFileAtomically(dir + "/points_projected.prj", crs.wkt1_esri() + "\n");

  nlohmann::json cameras = nlohmann::json::array();
  for (const auto& [id, image] : model.images()) {
    if (!image.registered) continue;
    const Eigen::Vector3d enu = image.pose.Center();
    const GeodeticPoint g = frame.ToGeodetic(enu);
    cameras.push_back({{"name", image.name},
                       {"enu_m", Vec(enu)},
                       {"latitude_deg", g.latitude_deg},
                       {"longitude_deg", g.longitude_deg},
                       {"height_m", g.height_m},
                       {"projected_m", Vec(crs.FromGeodetic(g))}});
  }
  nlohmann::json j;
  j["method"] = ToString(prepared.options.method);
  j["frame"] = {
      {"name", "local east-north-up"},
      {"axes", "x east, y north, z up (WGS84 ellipsoid normal at the origin)"},
      {"units", "metre"},
      {"origin",
       {{"latitude_deg", o.latitude_deg},
        {"longitude_deg", o.longitude_deg},
        {"height_m", o.height_m},
        {"datum", "WGS84, ellipsoidal height"}}},
      {"proj_pipeline_from_wgs84_lon_lat_h", frame.definition()},
      {"used_by", {"sparse/", "points.ply", "cameras.ply"}}};
  j["projected"] = {{"crs", crs.definition()},
                    {"name", crs.name()},
                    {"units", "metre"},
                    {"z", "WGS84 ellipsoidal height"},
                    {"points", kProjectedPlyName},
                    {"wkt", "crs.wkt"},
                    {"esri_prj", "points_projected.prj"}};
  j["cameras"] = cameras;
  WriteFileAtomically(dir + "/georeference.json", j.dump(2) + "\n");
}

}  // namespace vantage
