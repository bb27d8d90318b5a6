// A visual vocabulary: the k-means centres ("visual words") of a sample of
// a folder's RootSIFT descriptors, the codebook of the global descriptors
// (bag of words or VLAD, global_descriptor.h). Clustering is OpenCV's
// cv::kmeans (k-means++ seeding), word assignment OpenCV's exact brute-force
// matcher.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "pipeline/model/feature_types.h"

namespace vantage {

using WordMatrix = Eigen::Matrix<float, Eigen::Dynamic, 128, Eigen::RowMajor>;

// Each global descriptor's own sizes: DefaultVocabularyOptions
// (global_descriptor.h). These defaults are VLAD's.
struct VocabularyOptions {
  // VLAD: 64 words, its usual size (Jegou et al. 2010; Arandjelovic and
  // Zisserman 2013), 8,192 dimensions. Bag of words: 1,024, as many as
  // ~50 training descriptors a word allow in a sample clustered in tens
  // of seconds on 2 threads; more words split one surface's descriptors
  // across words by noise, fewer merge unrelated surfaces into one word.
  int num_words = 64;
  // Descriptors clustered, taken evenly from every image: ~50 a word
  // already places k-means centres to within the descriptors' noise (a
  // few grey levels); VLAD's 64 words afford ~500.
  int training_descriptors = 32768;
  int max_iterations = 30;  // Lloyd iterations (converged well before)
  uint64_t seed = 0;        // k-means++ seeding

  std::string Check() const;  // empty if valid
};

struct VisualVocabulary {
  WordMatrix words;           // one row per word, RootSIFT units (0..255)
  int trained_on_images = 0;  // folder size when trained (retraining rule)
  bool empty() const { return words.rows() == 0; }
};

// `count` rows of `descriptors` at an even stride (all rows if fewer):
// keypoints come ordered by scale, so a stride samples every scale.
Descriptors SampleDescriptorRows(const Descriptors& descriptors, int count);

// k-means of `sample` (rows) into min(num_words, rows) words. Deterministic
// for a given seed. Throws std::invalid_argument on invalid options or an
// empty sample.
VisualVocabulary TrainVocabulary(const Descriptors& sample,
                                 const VocabularyOptions& options,
                                 int trained_on_images);

// The nearest word (L2) of every row.
std::vector<int> AssignWords(const Descriptors& descriptors,
                             const VisualVocabulary& vocabulary);

}  // namespace vantage
