// Internal to features/retrieval: the inverted-file search that
// RetrieveNearestImages switches to for large folders. The rows are split
// into about sqrt(n) lists by spherical k-means (faiss), and each image is
// compared only with the rows of the few lists whose centres are nearest
// it: about n^1.5 dot products instead of n^2. The comparisons of a list
// are one matrix product (its probing images against its rows), as in the
// exact search: faiss' own IVF scan compares rows one at a time, measured
// 10x slower per dot product on 8,192-value rows, which cancelled the
// saving up to 10,000 images.
#pragma once

#include <vector>

#include "features/retrieval/image_retrieval.h"

namespace vantage::internal {

struct InvertedFileOptions {
  // Lists scanned per query. Each image's nearest images lie in its own
  // list or the next nearest (the lists are clusters of look-alike
  // images), so a handful suffice at any n; the fraction of the folder
  // compared, probes / sqrt(n), falls as the folder grows.
  int probes = 8;
  // k-means is trained on at most this many rows per list (faiss warns
  // below 39 and gains little above 256): bounded training cost.
  int training_rows_per_list = 16;
  int training_iterations = 10;
  unsigned seed = 1;  // k-means' sample and start: the same lists each run
};

// Same contract as RetrieveNearestImages, approximately: images in lists
// the query does not probe are not compared.
std::vector<std::vector<RetrievedImage>> RetrieveByInvertedFile(
    const GlobalDescriptorMatrix& descriptors, int k, int num_threads,
    const InvertedFileOptions& options);

}  // namespace vantage::internal
