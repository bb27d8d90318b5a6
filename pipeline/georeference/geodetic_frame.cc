#include "pipeline/georeference/geodetic_frame.h"

#include <proj.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <regex>

#include "pipeline/base/error.h"

namespace vantage {

// One PROJ context per transformation: PROJ's contexts are not shared
// between threads, and a context of its own keeps each object usable from
// any one thread. PROJ's own log is silenced: errors become one line of
// ours.
struct ProjTransform {
  PJ_CONTEXT* context = nullptr;
  PJ* pj = nullptr;
  ProjTransform() : context(proj_context_create()) {
    proj_log_level(context, PJ_LOG_NONE);
  }
  ~ProjTransform() {
    if (pj != nullptr) proj_destroy(pj);
    proj_context_destroy(context);
  }
  ProjTransform(const ProjTransform&) = delete;
  ProjTransform& operator=(const ProjTransform&) = delete;
  std::string LastError() const {
    const char* s =
        proj_context_errno_string(context, proj_context_errno(context));
    return s != nullptr ? s : "unknown PROJ error";
  }
};

namespace {

std::string Fixed(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.*f", digits, v);
  return buf;
}

Eigen::Vector3d Trans(const ProjTransform& t, PJ_DIRECTION direction,
                      const Eigen::Vector3d& in) {
  const PJ_COORD out =
      proj_trans(t.pj, direction, proj_coord(in.x(), in.y(), in.z(), 0));
  return {out.xyz.x, out.xyz.y, out.xyz.z};
}

// "WGS84 UTM 33N" (OpenDroneMap's spelling) as "EPSG:32633"; anything else
// as given, with +type=crs added to a PROJ string that lacks it.
std::string NormaliseDefinition(const std::string& definition) {
  static const std::regex utm(R"(^\s*WGS84\s+UTM\s+(\d{1,2})\s*([NnSs])\s*$)");
  std::smatch m;
  if (std::regex_match(definition, m, utm)) {
    const int zone = std::stoi(m[1]);
    const bool north = m[2] == "N" || m[2] == "n";
    return "EPSG:" + std::to_string((north ? 32600 : 32700) + zone);
  }
  if (definition == "WGS84" || definition == "WGS 84") return "EPSG:4326";
  if (!definition.empty() && definition[0] == '+' &&
      definition.find("+type=crs") == std::string::npos) {
    return definition + " +type=crs";
  }
  return definition;
}

// The CRS `definition` names, or an InputError naming `what`.
PJ* CreateCrs(ProjTransform& t, const std::string& definition,
              const std::string& what) {
  PJ* crs = proj_create(t.context, definition.c_str());
  if (crs == nullptr || !proj_is_crs(crs)) {
    if (crs != nullptr) proj_destroy(crs);
    throw InputError(what + ": unknown coordinate reference system '" +
                     definition +
                     "' (expected EPSG:N, WGS84, WGS84 UTM 33N or a PROJ "
                     "string)");
  }
  return crs;
}

// `from` -> `to`, with longitude before latitude whatever the CRS's axis
// order (PROJ's normalisation for visualisation).
void CreateCrsToCrs(ProjTransform& t, const std::string& from,
                    const std::string& to, const std::string& what) {
  PJ* raw =
      proj_create_crs_to_crs(t.context, from.c_str(), to.c_str(), nullptr);
  if (raw == nullptr) {
    throw InputError(what + ": no transformation from " + from + " to " + to +
                     ": " + t.LastError());
  }
  t.pj = proj_normalize_for_visualization(t.context, raw);
  proj_destroy(raw);
  if (t.pj == nullptr) {
    throw InputError(what + ": cannot normalise the transformation from " +
                     from + ": " + t.LastError());
  }
}

std::string AsWkt(ProjTransform& t, PJ* crs, PJ_WKT_TYPE type) {
  const char* const options[] = {"MULTILINE=NO", nullptr};
  const char* wkt = proj_as_wkt(t.context, crs, type, options);
  return wkt != nullptr ? wkt : "";
}

}  // namespace

LocalFrame::LocalFrame(const GeodeticPoint& origin)
    : origin_(origin), transform_(std::make_shared<ProjTransform>()) {
  definition_ =
      "+proj=pipeline +step +proj=unitconvert +xy_in=deg +xy_out=rad "
      "+step +proj=cart +ellps=WGS84 +step +proj=topocentric +ellps=WGS84 "
      "+lon_0=" +
      Fixed(origin.longitude_deg, 9) +
      " +lat_0=" + Fixed(origin.latitude_deg, 9) +
      " +h_0=" + Fixed(origin.height_m, 4);
  transform_->pj = proj_create(transform_->context, definition_.c_str());
  if (transform_->pj == nullptr) {
    throw InputError("local frame at " + Fixed(origin.latitude_deg, 7) + ", " +
                     Fixed(origin.longitude_deg, 7) +
                     ": PROJ refused it: " + transform_->LastError());
  }
}

Eigen::Vector3d LocalFrame::ToEnu(const GeodeticPoint& p) const {
  return Trans(*transform_, PJ_FWD,
               {p.longitude_deg, p.latitude_deg, p.height_m});
}

GeodeticPoint LocalFrame::ToGeodetic(const Eigen::Vector3d& enu) const {
  const Eigen::Vector3d g = Trans(*transform_, PJ_INV, enu);
  return {g.y(), g.x(), g.z()};
}

ProjectedCrs ProjectedCrs::FromDefinition(const std::string& definition,
                                          const std::string& what) {
  ProjectedCrs out;
  out.transform_ = std::make_shared<ProjTransform>();
  ProjTransform& t = *out.transform_;
  const std::string def = NormaliseDefinition(definition);
  PJ* crs = CreateCrs(t, def, what);
  if (proj_get_type(crs) != PJ_TYPE_PROJECTED_CRS) {
    const std::string name = proj_get_name(crs) ? proj_get_name(crs) : "";
    proj_destroy(crs);
    throw InputError(what + ": '" + definition + "' (" + name +
                     ") is not a projected CRS (easting, northing in metres)");
  }
  out.name_ = proj_get_name(crs) ? proj_get_name(crs) : def;
  out.wkt2_ = AsWkt(t, crs, PJ_WKT2_2019);
  out.wkt1_esri_ = AsWkt(t, crs, PJ_WKT1_ESRI);
  const char* auth = proj_get_id_auth_name(crs, 0);
  const char* code = proj_get_id_code(crs, 0);
  out.definition_ =
      auth != nullptr && code != nullptr ? std::string(auth) + ":" + code : def;
  proj_destroy(crs);
  // From WGS84 as two dimensions: the height passes through unchanged.
  CreateCrsToCrs(t, "EPSG:4326", def, what);
  return out;
}

ProjectedCrs ProjectedCrs::UtmAt(const GeodeticPoint& p) {
  const int zone = std::clamp(
      static_cast<int>(std::floor((p.longitude_deg + 180.0) / 6.0)) + 1, 1, 60);
  const int code = (p.latitude_deg >= 0 ? 32600 : 32700) + zone;
  return FromDefinition("EPSG:" + std::to_string(code), "UTM zone");
}

Eigen::Vector3d ProjectedCrs::FromGeodetic(const GeodeticPoint& p) const {
  return Trans(*transform_, PJ_FWD,
               {p.longitude_deg, p.latitude_deg, p.height_m});
}

CrsToWgs84::CrsToWgs84(const std::string& definition, const std::string& what)
    : transform_(std::make_shared<ProjTransform>()) {
  const std::string def = NormaliseDefinition(definition);
  PJ* crs = CreateCrs(*transform_, def, what);
  name_ = proj_get_name(crs) ? proj_get_name(crs) : def;
  proj_destroy(crs);
  CreateCrsToCrs(*transform_, def, "EPSG:4326", what);
}

GeodeticPoint CrsToWgs84::Convert(const Eigen::Vector3d& xyz) const {
  const Eigen::Vector3d g = Trans(*transform_, PJ_FWD, xyz);
  return {g.y(), g.x(), g.z()};
}

}  // namespace vantage
