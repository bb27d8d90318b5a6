// Images that matched but can never be placed, and why, in words a person
// can act on: a copy of another image, or a camera that only turned on the
// spot (a panorama). Read from the pairs stored in the workspace, so a
// resumed run says the same as an uninterrupted one. The reconstruct
// stage gives these reasons for images the mapper could not register,
// instead of the mapper's "no verified pair with ... inliers".
#pragma once

#include <map>
#include <string>
#include <vector>

#include "io/workspace/workspace_database.h"

namespace vantage {

// Image id -> reason, e.g. "identical to 0001.jpg (98% of its features at
// the same pixel)" or "the camera only rotated about one point (a
// panorama): no baseline to triangulate", over the `selected` pairs.
std::map<ImageId, std::string> DiagnoseDegenerateImages(
    WorkspaceDatabase& db, const std::vector<PairId>& selected);

}  // namespace vantage
