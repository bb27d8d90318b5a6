// The files a georeferenced model is written with, beside points.ply and
// sparse/ (which hold the local ENU frame, metres):
//   georeference.json      the frame, its origin (latitude, longitude,
//                          height), the PROJ definitions, the projected
//                          CRS, each camera centre in ENU, WGS84 and the
//                          projected CRS
//   crs.wkt                the projected CRS as WKT2 (2019)
//   points_projected.ply   the points in the projected CRS, x y z as
//                          double (easting, northing, ellipsoidal height):
//                          float32 resolves only ~0.5 m at UTM northings
//   points_projected.prj   the same CRS as ESRI WKT1, the .prj GIS tools
//                          read beside a file of the same name
// Every file through a temporary name.
#pragma once

#include <string>

#include "pipeline/georeference/georeference.h"

namespace vantage {

inline constexpr const char* kProjectedPlyName = "points_projected.ply";

void WriteGeoreferenceOutputs(const PreparedGeoreference& prepared,
                              const Reconstruction& model,
                              const std::string& dir);

}  // namespace vantage
