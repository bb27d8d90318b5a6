// What COLMAP's text (colmap_model.cc) and binary (colmap_binary_model.cc)
// writers share: which parts of a model COLMAP is given, and the pose as
// COLMAP stores it. Private to io/.
#pragma once

#include <array>
#include <string>

#include "pipeline/model/reconstruction.h"

namespace vantage::io_internal {

// Throws InputError (naming `dir`) for what COLMAP cannot store: a BAL
// camera, an image name that is empty or holds a line break, an image of a
// missing camera. Then creates `dir` (throws InputError if it cannot).
void PrepareColmapFolder(const Reconstruction& reconstruction,
                         const std::string& dir);

// Only registered images are written (COLMAP's convention).
bool IsWritten(const Reconstruction& reconstruction, ImageId image_id);

// Track elements of a point that COLMAP will find: those in images it
// reads. A point with none is left out.
size_t NumWrittenElements(const Reconstruction& reconstruction,
                          const Point3D& point);

// The world-to-camera rotation as a unit quaternion (w, x, y, z), w >= 0
// as COLMAP keeps it.
std::array<double, 4> ColmapQuaternion(const Pose& pose);

}  // namespace vantage::io_internal
