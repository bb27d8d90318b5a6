// The view graph's relative rotations checked around its triangles: going
// round a loop of three pairs must bring a camera back to itself. A wrong
// pair (a repeated structure, a symmetric object, a mismatched E) breaks
// every loop it is in, while a right pair has at least one loop that
// closes, so this removes wrong pairs before rotation averaging sees them
// (Zach, Klopschitz, Pollefeys, "Disambiguating visual relations using loop
// constraints", CVPR 2010, the triangle case).
#pragma once

#include <vector>

#include "pipeline/global/rotation_averaging.h"

namespace vantage {

struct CycleCheckResult {
  // Per edge: false when it is in at least one triangle and none of its
  // triangles closes within the tolerance.
  std::vector<bool> consistent;
  size_t triangles = 0;         // triangles checked
  size_t closed_triangles = 0;  // that closed
  size_t removed = 0;           // edges marked inconsistent
};

// `tolerance_deg[e]`: the loop error edge e's triangles may show, in
// degrees, for a triangle the mean of its three edges' values (the caller
// turns pixels at each pair's focal length into an angle). Edges between
// the same two images more than once keep only the first.
CycleCheckResult CheckTriangles(const std::vector<RelativeRotation>& edges,
                                const std::vector<double>& tolerance_deg);

}  // namespace vantage
