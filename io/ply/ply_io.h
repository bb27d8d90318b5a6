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
  // Relative to `offset`: a point is offset + xyz. ReadPly sets the offset
  // to the first vertex, rounded to whole units, when the file stores
  // double coordinates beyond float32's millimetre range (8,192 units: a
  // georeferenced cloud, where float32 resolves only ~0.5 m at UTM
  // northings); zero otherwise, so xyz is then the file's coordinates.
  std::vector<Eigen::Vector3f> xyz;
  std::vector<std::array<uint8_t, 3>> rgb;  // empty if the file has none
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();
  std::vector<std::string> comments;  // the file's header comments
};

// Writes to a temporary name and renames; throws InputError on failure.
void WritePly(const PointCloud& cloud, const std::string& path);
// Throws InputError "FILE: problem" for a missing, truncated or non-PLY
// file, an unsupported format, and one with no vertices (or faces only).
PointCloud ReadPly(const std::string& path);
// A cloud in absolute coordinates that float32 cannot hold to a
// millimetre (a projected CRS): x y z as double, red green blue uchar,
// binary little-endian, each of `comments` as a header comment line (the
// CRS, the units). Through a temporary name, as WritePly.
void WriteDoublePly(const std::vector<Eigen::Vector3d>& xyz,
                    const std::vector<std::array<uint8_t, 3>>& rgb,
                    const std::vector<std::string>& comments,
                    const std::string& path);
PointCloud CloudFromReconstruction(const Reconstruction& reconstruction);

}  // namespace vantage
