// Nearest images by global descriptor, ranked by inner product (the
// descriptors are unit vectors, so by cosine similarity). Exact search is
// blocks of a matrix product, so memory stays at a block of rows whatever
// the number of images, but its time grows as n^2; from a few thousand
// images an inverted file (k-means lists from faiss,
// approximate_retrieval.h) compares each image with about 8 sqrt(n)
// others instead.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

namespace vantage {

// One row per image, unit length (features/retrieval/global_descriptor.h).
using GlobalDescriptorMatrix =
    Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

struct RetrievedImage {
  int image = 0;  // row index
  float similarity = 0;
};

enum class RetrievalSearch {
  kAuto,          // exact below kInvertedFileFromImages, inverted file above
  kExact,         // every pair compared
  kInvertedFile,  // faiss IVF: approximate, about n^1.5
};

// Where kAuto switches to the inverted file. Both costs depend only on n
// and the row length. Measured on 2 threads with 8,192-value rows
// (`vantage bench-retrieval`, README "Scaling to a million photos"):
// exact 0.8 / 1.9 / 5.0 / 21 s at 2k / 3k / 5k / 10k images, the
// inverted file 1.1 / 1.2 / 1.8 / 3.0 s (k-means included). It switches
// where the saving passes 2x; below, exact search costs about as much and
// finds every neighbour.
constexpr int kInvertedFileFromImages = 4000;

// Each image's min(k, n - 1) most similar other images, most similar
// first; equal similarities go to the lower index, so the result is the
// same on every run (the inverted file's lists are seeded). Throws
// std::invalid_argument if k < 1.
std::vector<std::vector<RetrievedImage>> RetrieveNearestImages(
    const GlobalDescriptorMatrix& descriptors, int k, int num_threads,
    RetrievalSearch search = RetrievalSearch::kAuto);

// The search kAuto uses for n images.
RetrievalSearch ResolveRetrievalSearch(RetrievalSearch search, int64_t n);

// The share of `exact`'s neighbours (over every image) that `found` also
// holds for the same image: an approximate search's recall.
double NeighbourRecall(const std::vector<std::vector<RetrievedImage>>& exact,
                       const std::vector<std::vector<RetrievedImage>>& found);

}  // namespace vantage
