// Nearest images by global descriptor: exact inner-product search (the
// descriptors are unit vectors, so this ranks by cosine similarity), as
// blocks of a matrix product so that memory stays at a block of rows
// whatever the number of images.
#pragma once

#include <Eigen/Core>
#include <vector>

namespace vantage {

// One row per image, unit length (features/retrieval/global_descriptor.h).
using GlobalDescriptorMatrix =
    Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

struct RetrievedImage {
  int image = 0;  // row index
  float similarity = 0;
};

// Each image's min(k, n - 1) most similar other images, most similar
// first; equal similarities go to the lower index, so the result is the
// same on every run. Throws std::invalid_argument if k < 1.
std::vector<std::vector<RetrievedImage>> RetrieveNearestImages(
    const GlobalDescriptorMatrix& descriptors, int k, int num_threads);

}  // namespace vantage
