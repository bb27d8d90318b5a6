// Finding the COLMAP text model a command was pointed at.
#pragma once

#include <string>

namespace vantage {

// FindColmapTextModel (io/models/colmap_model.h) for a folder the user named:
// the folder holding cameras.txt (DIR, DIR/sparse or DIR/sparse/0).
// Throws InputError naming DIR when it is not a folder or holds no model.
std::string RequireColmapTextModel(const std::string& dir);

}  // namespace vantage
