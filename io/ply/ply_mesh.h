// A small coloured triangle mesh as binary little-endian PLY, written by
// our own code for the reason given in ply_io.cc (assimp 5.2's binary
// exporter writes colours as floats while declaring uchar):
//
//   element vertex N   float x, y, z; uchar red, green, blue
//   element face M     list uchar int vertex_indices (3 per face)
//
// Vertices used by no face are allowed; they show as points, which is how
// a point cloud and camera frusta share one file.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace vantage {

struct ColouredMesh {
  std::vector<Eigen::Vector3f> vertices;
  std::vector<std::array<uint8_t, 3>> colours;  // one per vertex
  std::vector<std::array<uint32_t, 3>> triangles;
};

// Writes to a temporary name and renames. Throws InputError if the mesh is
// inconsistent (colour count, an index out of range) or cannot be written.
void WriteMeshPly(const ColouredMesh& mesh, const std::string& path);

}  // namespace vantage
