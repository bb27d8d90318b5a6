// Ground control points in OpenDroneMap's gcp_list.txt format: the first
// line names the coordinate reference system ("EPSG:N", "WGS84",
// "WGS84 UTM 33N" or a PROJ string), then one line per observation:
//   geo_x geo_y geo_z pixel_x pixel_y image_name [gcp_name [extras...]]
// Lines of one point (one name, or, unnamed, the same coordinates) are its
// observations in several images. '#' starts a comment; blank lines are
// skipped. Pixels are ODM's: x right, y down, from the image's top-left
// corner, the centre of the top-left pixel at 0.5 (COLMAP's convention,
// ours too).
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

namespace vantage {

struct GcpObservation {
  std::string image_name;
  Eigen::Vector2d pixel = Eigen::Vector2d::Zero();
  int line = 0;  // in the file, for messages
};

struct GroundControlPoint {
  std::string name;  // given, or "gcp-N" in order of first appearance
  Eigen::Vector3d geo = Eigen::Vector3d::Zero();  // in the file's CRS
  std::vector<GcpObservation> observations;
  int line = 0;  // first line of this point
};

struct GcpList {
  std::string path;
  std::string crs;                         // the first line, trimmed
  std::vector<GroundControlPoint> points;  // in order of first appearance
};

// Throws InputError "PATH:LINE: problem" (missing CRS line, too few
// fields, a non-number, one name with two different coordinates). The CRS
// itself is checked by CrsToWgs84 (geodetic_frame.h).
GcpList ReadGcpList(const std::string& path);

}  // namespace vantage
