// COLMAP's binary model: cameras.bin, images.bin and points3D.bin, as
// COLMAP 3.8 writes and reads them (Reconstruction::Write*Binary), for the
// tools that read only the binary form, and read back (`vantage`'s Python
// Reconstruction.read). Same content as the text model
// (io/models/colmap_model.h): registered images, of each point the track
// elements in registered images, our ids, world-to-camera poses.
//
// All numbers little-endian:
//   cameras.bin   u64 count; per camera u32 id, i32 model (PINHOLE 1,
//                 SIMPLE_RADIAL 2, RADIAL 3), u64 width, u64 height,
//                 f64 params[]
//   images.bin    u64 count; per image u32 id, f64 qw qx qy qz tx ty tz,
//                 u32 camera id, name + NUL, u64 n, n x (f64 x, f64 y,
//                 u64 point id, 2^64 - 1 for none)
//   points3D.bin  u64 count; per point u64 id, f64 x y z, u8 r g b,
//                 f64 error, u64 n, n x (u32 image id, u32 point2D index)
#pragma once

#include <string>

#include "pipeline/model/reconstruction.h"

namespace vantage {

// Writes the three files into DIR (created if needed), each through a
// temporary name and a rename. Throws InputError as WriteColmapText does.
void WriteColmapBinary(const Reconstruction& reconstruction,
                       const std::string& dir);

// Reads DIR/cameras.bin, images.bin and points3D.bin (ours or COLMAP's),
// as ReadColmapText reads the text model (io/models/colmap_model.h): ids
// kept, points renumbered in file order, SIMPLE_PINHOLE read as PINHOLE.
// Throws InputError "FILE: byte N: problem" for a missing or truncated
// file, a count larger than the file, a non-finite number, an unsupported
// camera model, a duplicate id, trailing data, or a track and a 2D point
// that disagree.
Reconstruction ReadColmapBinary(const std::string& dir);

}  // namespace vantage
