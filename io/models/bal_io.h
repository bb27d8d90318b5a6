// Reading and writing "Bundle Adjustment in the Large" problems (plain text
// or .bz2). BAL camera i becomes camera and image i+1 (model BAL), point j
// becomes 3D point j+1; observation pixels keep BAL's convention (origin at
// the image centre, y up).
#pragma once

#include <string>

#include "pipeline/model/reconstruction.h"

namespace vantage {

// Throws InputError "FILE:LINE: problem" on any malformed input: empty file,
// truncated body, non-numeric token, NaN/inf, index out of range, counts that
// disagree with the body, trailing data.
Reconstruction ReadBal(const std::string& path);

// Writes text BAL (".bz2" suffix compresses). Images are numbered in id
// order, points likewise. Written to a temporary name, then renamed.
void WriteBal(const Reconstruction& reconstruction, const std::string& path);

}  // namespace vantage
