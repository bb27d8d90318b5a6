// Coloured point clouds as PLY, through assimp: binary little-endian with
// x y z float and red green blue uchar per vertex.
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
// file and for one with no vertices.
PointCloud ReadPly(const std::string& path);
PointCloud CloudFromReconstruction(const Reconstruction& reconstruction);

}  // namespace vantage
