// Coloured point clouds as PLY, by our own reader and writer (ply_io.cc
// says why not assimp). Written: binary little-endian, x y z float and red
// green blue uchar per vertex. Read: ours, COLMAP's, MeshLab's and
// CloudCompare's: ASCII or binary of either byte order, float or double
// coordinates, colour as uchar or as float in 0..1, other properties
// (normals, alpha, quality) and elements (faces) skipped.
#pragma once

#include <array>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "pipeline/model/reconstruction.h"

namespace vantage {

struct PointCloud {
  std::vector<Eigen::Vector3f> xyz;
  std::vector<std::array<uint8_t, 3>> rgb;  // empty if the file has none
};

// Writes to a temporary name and renames; throws InputError on failure.
void WritePly(const PointCloud& cloud, const std::string& path);
// Throws InputError "FILE: problem" for a missing, truncated or non-PLY
// file, an unsupported format, and one with no vertices (or faces only).
PointCloud ReadPly(const std::string& path);
PointCloud CloudFromReconstruction(const Reconstruction& reconstruction);

}  // namespace vantage
