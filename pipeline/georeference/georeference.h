// Georeferencing a finished model: from the images' EXIF GPS (a robust
// similarity of the camera centres onto the fixes) or from ground control
// points (triangulated from their marked pixels, a robust similarity onto
// their surveyed positions, then a bundle adjustment holding them with a
// position prior). The model ends in a local east-north-up frame in metres
// (origin stated); a projected CRS (UTM at the origin by default) is
// written beside it (georeference_outputs.h).
//
// Two steps, so that a bad request fails before hours of work:
// PrepareGeoreference reads and checks everything that does not need the
// model (the GCP file, its CRS, its image names, the GPS fixes, --crs);
// Georeference then moves the model.
#pragma once

#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "ba/bundle_adjustment.h"
#include "pipeline/georeference/gcp_list.h"
#include "pipeline/georeference/geodetic_frame.h"
#include "pipeline/model/reconstruction.h"

namespace vantage {

enum class GeoreferenceMethod { kNone, kGps, kGcp };
const char* ToString(GeoreferenceMethod m);

struct GeoreferenceOptions {
  GeoreferenceMethod method = GeoreferenceMethod::kNone;
  std::string gcp_file;              // kGcp: OpenDroneMap's gcp_list.txt
  std::set<std::string> gcp_checks;  // GCP names kept out of the fit
  // GPS: a camera centre is an inlier within this distance of its fix
  // after the fit. Phone and consumer GPS is good to ~3-5 m (1 sigma)
  // horizontally in the open and 1.5-2x worse vertically, worse between
  // buildings; 10 m keeps fixes within ~2-3 sigma and rejects the jumps of
  // tens of metres multipath and a cold start make.
  double gps_inlier_m = 10;
  // GCPs: a triangulated control point is an inlier of the similarity
  // within this distance of its surveyed position, or 2% of the control
  // points' extent if that is more (an SfM model drifts up to ~1% of the
  // site before any control). A wrong coordinate or a marker clicked on
  // the wrong object is off by more; surveyed points (centimetres) and a
  // small site's model (decimetres) agree within 1 m.
  double gcp_inlier_m = 1;
  // Standard deviation of each surveyed GCP coordinate, metres: GNSS-RTK
  // surveys are good to 1-3 cm horizontally, 2-5 cm vertically. Weighs the
  // prior against the pixel residuals (one unit per pixel).
  double gcp_sigma_m = 0.03;
  std::string crs;  // projected output CRS; empty: the UTM zone of the origin
  uint32_t seed = 0;
  // The final adjustment with the GCPs (Ceres; ba/bundle_adjustment.h).
  IntrinsicsRefinement refine_intrinsics = IntrinsicsRefinement::kAll;
  double loss_scale_px = 1;
  int threads = 2;

  std::string Check() const;  // empty if valid
};

// A GCP in the local frame, ready for the model.
struct PreparedGcp {
  std::string name;
  bool check = false;  // a check point: not in the fit, residual reported
  GeodeticPoint geodetic;
  Eigen::Vector3d enu = Eigen::Vector3d::Zero();
  std::vector<GcpObservation> observations;
};

struct PreparedGeoreference {
  GeoreferenceOptions options;
  std::optional<LocalFrame> frame;  // empty for kNone
  std::optional<ProjectedCrs> crs;
  std::map<std::string, Eigen::Vector3d> gps_enu;  // image name -> fix, ENU
  int images_with_gps = 0;
  int images_without_gps_altitude = 0;
  std::vector<PreparedGcp> gcps;
  std::string gcp_crs_name;
};

// The images' EXIF fixes (name -> position; height from the EXIF
// altitude) and every image name of the folder, for the checks.
struct GeoreferenceImages {
  std::string folder;  // for messages
  std::vector<std::string> names;
  std::map<std::string, GeodeticPoint> gps;  // only images with a full fix
  int gps_without_altitude = 0;  // latitude and longitude but no altitude
};

// Throws InputError naming the file or option: an unreadable or malformed
// GCP file, an unknown CRS, an image name not in the folder, a check point
// name not in the file, fewer than three usable control points (three
// needed, each marked in two images), fewer than three images with GPS;
// --crs not a projected CRS.
PreparedGeoreference PrepareGeoreference(const GeoreferenceOptions& options,
                                         const GeoreferenceImages& images);

// Moves `model` into the local frame and returns the report.json section.
// Throws InputError when the model cannot carry it (fewer than three
// registered images with GPS or GCPs triangulated, all on a line, no three
// agreeing); `model` is then unchanged.
nlohmann::json Georeference(const PreparedGeoreference& prepared,
                            Reconstruction* model);

}  // namespace vantage
