// What `vantage inspect` looks at: a PLY cloud, or a reconstruction folder
// (ours: OUT/sparse/ + OUT/report.json; or a bare COLMAP text model, also
// in sparse/ or sparse/0/), loaded into a cloud and, for a folder, the model
// and the report.
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "io/ply/ply_io.h"
#include "pipeline/model/reconstruction.h"

namespace vantage {

struct InspectInput {
  std::string path;         // as given
  std::string model_dir;    // folder holding cameras.txt; empty for a cloud
  std::string report_path;  // report.json read; empty if none
  // The cloud: the PLY's points, or the model's 3D points (the same points
  // as our points.ply, which is written from them).
  PointCloud cloud;
  std::optional<Reconstruction> model;
  std::optional<nlohmann::json> report;
  // The coordinate frame and units, as far as the files say: a folder's
  // georeference.json (reconstruct --georeference / --gcp), a PLY's "crs"
  // and "units" comments (points_projected.ply), else not stated.
  std::string frame;
  std::string units;

  bool IsReconstruction() const { return model.has_value(); }
};

// Throws InputError "PATH: problem" for a missing path, a folder with no
// text model (or a binary one), an unreadable PLY or model, and a
// report.json that is not JSON.
InspectInput LoadInspectInput(const std::string& path);

}  // namespace vantage
