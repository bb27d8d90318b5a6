#include "io/ply/ply_mesh.h"

#include <cstdint>
#include <cstring>

#include "io/files/output_file.h"
#include "pipeline/base/error.h"

namespace vantage {
namespace {

using io_internal::ChunkedWriter;
using io_internal::OutputFile;

// PLY binary_little_endian is little-endian whatever the host is.
template <typename T>
void PutLittleEndian(T value, char* out) {
  static_assert(sizeof(T) == 4, "32-bit values only");
  uint32_t bits;
  std::memcpy(&bits, &value, sizeof(bits));
  for (int i = 0; i < 4; ++i) out[i] = static_cast<char>(bits >> (8 * i));
}

}  // namespace

void WriteMeshPly(const ColouredMesh& mesh, const std::string& path) {
  if (mesh.colours.size() != mesh.vertices.size()) {
    throw InputError(
        path + ": cannot write PLY: " + std::to_string(mesh.vertices.size()) +
        " vertices but " + std::to_string(mesh.colours.size()) + " colours");
  }
  for (const auto& triangle : mesh.triangles) {
    for (uint32_t index : triangle) {
      // The file stores signed ints, as MeshLab and assimp expect.
      if (index >= mesh.vertices.size() || index > INT32_MAX) {
        throw InputError(path + ": cannot write PLY: face index " +
                         std::to_string(index) + " out of range");
      }
    }
  }
  OutputFile file(path, OutputFile::Compression::kNone);
  ChunkedWriter out(&file);
  out.Append(
      "ply\nformat binary_little_endian 1.0\ncomment written by "
      "Vantage\nelement vertex " +
      std::to_string(mesh.vertices.size()) +
      "\nproperty float x\nproperty float y\nproperty float z\n"
      "property uchar red\nproperty uchar green\nproperty uchar blue\n"
      "element face " +
      std::to_string(mesh.triangles.size()) +
      "\nproperty list uchar int vertex_indices\nend_header\n");
  char vertex[15];
  for (size_t i = 0; i < mesh.vertices.size(); ++i) {
    for (int k = 0; k < 3; ++k) {
      PutLittleEndian(mesh.vertices[i][k], vertex + 4 * k);
    }
    for (int c = 0; c < 3; ++c) {
      vertex[12 + c] = static_cast<char>(mesh.colours[i][c]);
    }
    out.Append(std::string_view(vertex, sizeof(vertex)));
  }
  char face[13];
  face[0] = 3;
  for (const auto& triangle : mesh.triangles) {
    for (int k = 0; k < 3; ++k) {
      PutLittleEndian(static_cast<int32_t>(triangle[k]), face + 1 + 4 * k);
    }
    out.Append(std::string_view(face, sizeof(face)));
  }
  out.Flush();
  file.Commit();
}

}  // namespace vantage
