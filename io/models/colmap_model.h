// COLMAP's text model: cameras.txt, images.txt and points3D.txt, in the
// layout COLMAP 3.8 writes and reads (Reconstruction::Write*Text), so that a
// model of ours opens in COLMAP and a model of COLMAP's can be evaluated.
//
//   cameras.txt   CAMERA_ID MODEL WIDTH HEIGHT PARAMS[]
//   images.txt    IMAGE_ID QW QX QY QZ TX TY TZ CAMERA_ID NAME, then a line
//                 of POINTS2D[] as (X, Y, POINT3D_ID), -1 for no 3D point
//   points3D.txt  POINT3D_ID X Y Z R G B ERROR TRACK[] as
//                 (IMAGE_ID, POINT2D_IDX)
//
// The pose (QW..TZ) is world-to-camera, as ours; pixels use the same
// convention (the centre of the top-left pixel is 0.5, 0.5), so neither is
// converted beyond angle-axis <-> unit quaternion.
#pragma once

#include <string>

#include "pipeline/model/reconstruction.h"

namespace vantage {

// Writes DIR/cameras.txt, DIR/images.txt and DIR/points3D.txt (creating DIR
// if needed), each through a temporary name and a rename. Numbers are
// written with 17 significant digits, as COLMAP does, so they read back
// exactly. Only registered images are written (COLMAP's convention), and
// of each point only the track elements in registered images. Ids are ours.
// Throws InputError for a BAL camera (COLMAP has no such model), an image
// name COLMAP cannot store (empty, or holding a line break), a non-finite
// number, or a file that cannot be written.
void WriteColmapText(const Reconstruction& reconstruction,
                     const std::string& dir);

// Reads the three files of DIR (ours or COLMAP's). Camera and image ids are
// kept; 3D points get our ids in file order (Reconstruction::AddPoint) and
// are linked through AddTrackElement. Every image read is registered.
// Models PINHOLE, SIMPLE_RADIAL and RADIAL are read as they are;
// SIMPLE_PINHOLE (f, cx, cy) is read as the equivalent PINHOLE (f, f, cx,
// cy). Throws InputError "FILE:LINE: problem" for a missing file, an
// unsupported camera model, a malformed or truncated line, a duplicate id,
// or a track and a 2D point that disagree about which point they belong to.
Reconstruction ReadColmapText(const std::string& dir);

// The folder of a text model inside DIR: DIR itself, DIR/sparse (our
// output folders) or DIR/sparse/0 (COLMAP's mapper output once converted),
// the first holding cameras.txt; "" when none does. Throws InputError when
// one of them holds a binary model (cameras.bin) instead, saying how to
// convert it.
std::string FindColmapTextModel(const std::string& dir);

}  // namespace vantage
