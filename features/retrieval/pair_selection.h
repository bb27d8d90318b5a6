// Which image pairs to match. Images are identified by their index into the
// name-sorted image list; every pair is returned as (i, j) with i < j, in
// lexicographic order, so the matching stage's output order is fixed.
#pragma once

#include <utility>
#include <vector>

namespace vantage {

// Every pair: n (n - 1) / 2 of them. Throws std::invalid_argument if
// num_images < 0.
std::vector<std::pair<int, int>> ExhaustivePairs(int num_images);

// Each image with the next `overlap` images in name order (a video or a
// walk-around sequence): (i, i+1) ... (i, i+overlap). Throws
// std::invalid_argument if num_images < 0 or overlap < 1.
std::vector<std::pair<int, int>> SequentialPairs(int num_images, int overlap);

}  // namespace vantage
