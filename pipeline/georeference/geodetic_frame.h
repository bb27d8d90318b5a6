// Coordinates on the WGS84 ellipsoid and the frames a georeferenced model
// is written in, all through PROJ (libproj): a local east-north-up (ENU)
// frame tangent to the ellipsoid at an origin (geodetic WGS84 -> ECEF ->
// topocentric, PROJ's `cart` and `topocentric` steps), a projected CRS
// (UTM by default, any EPSG code or PROJ definition on request) and the
// CRS a ground-control file states, read into WGS84.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <string>

namespace vantage {

// Latitude and longitude in degrees (north, east positive) and ellipsoidal
// height in metres, on WGS84.
struct GeodeticPoint {
  double latitude_deg = 0;
  double longitude_deg = 0;
  double height_m = 0;
};

struct ProjTransform;  // a PROJ context and transformation (geodetic_frame.cc)

// East, north, up in metres from `origin`: exact (no flat-earth
// approximation), so a site of any size keeps its shape.
class LocalFrame {
 public:
  explicit LocalFrame(const GeodeticPoint& origin);
  Eigen::Vector3d ToEnu(const GeodeticPoint& p) const;
  GeodeticPoint ToGeodetic(const Eigen::Vector3d& enu) const;
  const GeodeticPoint& origin() const { return origin_; }
  // The PROJ pipeline used, for the record (georeference.json).
  const std::string& definition() const { return definition_; }

 private:
  GeodeticPoint origin_;
  std::string definition_;
  std::shared_ptr<ProjTransform> transform_;
};

// A projected CRS (metres east and north on a map; heights pass through as
// WGS84 ellipsoidal heights).
class ProjectedCrs {
 public:
  // "EPSG:N" or any CRS PROJ knows; throws InputError naming `what` (the
  // option or file that gave it) unless it is a projected CRS.
  static ProjectedCrs FromDefinition(const std::string& definition,
                                     const std::string& what);
  // The UTM zone (WGS84, EPSG:326NN north / 327NN south) containing `p`.
  static ProjectedCrs UtmAt(const GeodeticPoint& p);

  Eigen::Vector3d FromGeodetic(const GeodeticPoint& p) const;
  const std::string& definition() const { return definition_; }  // "EPSG:N"
  const std::string& name() const { return name_; }  // "WGS 84 / UTM zone 33N"
  const std::string& wkt2() const { return wkt2_; }  // WKT2_2019
  const std::string& wkt1_esri() const { return wkt1_esri_; }  // for .prj

 private:
  std::string definition_, name_, wkt2_, wkt1_esri_;
  std::shared_ptr<ProjTransform> transform_;
};

// The CRS of a ground-control file, read into WGS84: `definition` as
// OpenDroneMap's gcp_list.txt writes it ("EPSG:N", "WGS84" for longitude,
// latitude, height, "WGS84 UTM 33N", or a PROJ string "+proj=utm ...").
// x, y, z as the file gives them (easting, northing, height; or longitude,
// latitude, height) -> WGS84. Throws InputError "`what`: unknown
// coordinate reference system '...'" when PROJ cannot make a CRS of it.
class CrsToWgs84 {
 public:
  CrsToWgs84(const std::string& definition, const std::string& what);
  GeodeticPoint Convert(const Eigen::Vector3d& xyz) const;
  const std::string& name() const { return name_; }

 private:
  std::string name_;
  std::shared_ptr<ProjTransform> transform_;
};

}  // namespace vantage
