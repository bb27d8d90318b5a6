// A visual vocabulary: the k-means centres ("visual words") of a sample of
// a folder's RootSIFT descriptors, the codebook of the VLAD global
// descriptors (global_descriptor.h). Clustering is OpenCV's cv::kmeans
// (k-means++ seeding), word assignment OpenCV's exact brute-force matcher.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "features/feature_types.h"

namespace vantage {

using WordMatrix = Eigen::Matrix<float, Eigen::Dynamic, 128, Eigen::RowMajor>;

struct VocabularyOptions {
  // 64 words: VLAD's usual size (Jegou et al. 2010; Arandjelovic and
  // Zisserman 2013), 8,192 dimensions, trained in seconds on a folder's
  // own sample; larger vocabularies need far more training descriptors
  // than a folder of tens of images holds.
  int num_words = 64;
  // Descriptors clustered, taken evenly from every image: ~500 a word is
  // enough for k-means centres to stop moving while clustering stays a few
  // seconds on 2 threads.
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
