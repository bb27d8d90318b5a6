// Registered cameras drawn as small pyramids ("frusta") for viewers such
// as MeshLab: the apex at the camera centre, the base at depth `size` in
// front of it, its four corners on the rays through the image corners
// (through the camera model, distortion included). Each frustum is 5
// vertices and 6 triangles (4 sides, the base as 2), all red, wound so
// that the normals point outwards. Written through io/ply/ply_mesh.h.
#pragma once

#include <string>

#include "io/ply/ply_mesh.h"
#include "pipeline/model/reconstruction.h"

namespace vantage {

// A frustum depth that reads well in a viewer: 5% of the scene extent
// (the largest distance between two camera centres; with all centres in
// one place, the diagonal of the 5th-95th percentile box of the points),
// but no deeper than the median distance from a camera to its nearest
// neighbour, so that frusta of a dense sequence do not run into each
// other. 1 when the model gives no scale at all.
double DefaultFrustumSize(const Reconstruction& reconstruction);

// The frusta of the registered images, in image id order (vertices 5 i ..
// 5 i + 4 are image i's apex, then the base corners at the image's top-left,
// top-right, bottom-right and bottom-left). Throws InputError for a camera
// with no image size (BAL cameras have none).
ColouredMesh CameraFrustaMesh(const Reconstruction& reconstruction,
                              double size);

// The frusta alone (cameras.ply).
void WriteCameraFrustaPly(const Reconstruction& reconstruction, double size,
                          const std::string& path);

// The coloured 3D points as face-less vertices, followed by the frusta, in
// one file (scene.ply, for --ply-with-cameras).
void WritePointsAndCamerasPly(const Reconstruction& reconstruction, double size,
                              const std::string& path);

}  // namespace vantage
