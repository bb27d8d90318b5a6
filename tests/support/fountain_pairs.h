// The verified pairs of fountain-P11 against the Strecha ground truth, at
// a given extraction size: shared by the quick test (1600 px) and the
// full-size one (the product's defaults).
#pragma once

namespace vantage {
namespace testing_data {

// Extracts the 11 images, matches and verifies all 55 pairs with the
// default options and the known K, and asserts (gtest EXPECTs): neighbours
// and second neighbours verify with enough inliers; every pair kept with a
// pose is within 0.5 deg in rotation and 2 deg in translation direction.
// Prints the distribution.
void CheckFountainPairs(int max_image_size, int max_features);

}  // namespace testing_data
}  // namespace vantage
