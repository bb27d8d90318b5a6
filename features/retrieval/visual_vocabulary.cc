#include "features/retrieval/visual_vocabulary.h"

#include <algorithm>
#include <opencv2/core.hpp>
#include <opencv2/features2d.hpp>
#include <stdexcept>

namespace vantage {
namespace {

cv::Mat ToFloatMat(const Descriptors& descriptors) {
  cv::Mat bytes(static_cast<int>(descriptors.rows()), 128, CV_8U,
                const_cast<uint8_t*>(descriptors.data()));
  cv::Mat values;
  bytes.convertTo(values, CV_32F);
  return values;
}

}  // namespace

std::string VocabularyOptions::Check() const {
  if (num_words < 2) return "vocabulary: at least 2 words";
  if (training_descriptors < num_words) {
    return "vocabulary: fewer training descriptors than words";
  }
  if (max_iterations < 1) return "vocabulary: at least 1 iteration";
  return "";
}

Descriptors SampleDescriptorRows(const Descriptors& descriptors, int count) {
  const Eigen::Index rows = descriptors.rows();
  if (count <= 0) return Descriptors(0, 128);
  if (rows <= count) return descriptors;
  Descriptors sample(count, 128);
  for (int i = 0; i < count; ++i) {
    // Row i * rows / count: evenly spread, first row included.
    sample.row(i) = descriptors.row(
        static_cast<Eigen::Index>(static_cast<int64_t>(i) * rows / count));
  }
  return sample;
}

VisualVocabulary TrainVocabulary(const Descriptors& sample,
                                 const VocabularyOptions& options,
                                 int trained_on_images) {
  if (const std::string why = options.Check(); !why.empty()) {
    throw std::invalid_argument(why);
  }
  if (sample.rows() == 0) {
    throw std::invalid_argument("vocabulary: no descriptors to train on");
  }
  const int k = static_cast<int>(
      std::min<Eigen::Index>(options.num_words, sample.rows()));
  const cv::Mat data = ToFloatMat(sample);
  cv::Mat labels;
  cv::Mat centres;
  // k-means++ draws from the calling thread's RNG: seeding it makes the
  // vocabulary, and so the selected pairs, the same on every run.
  cv::RNG& rng = cv::theRNG();
  const uint64 saved_state = rng.state;
  rng.state = options.seed * 0x9e3779b97f4a7c15ull + 1;  // never zero
  cv::kmeans(data, k, labels,
             cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS,
                              options.max_iterations, 0.01),
             /*attempts=*/1, cv::KMEANS_PP_CENTERS, centres);
  rng.state = saved_state;
  VisualVocabulary vocabulary;
  vocabulary.words.resize(k, 128);
  for (int i = 0; i < k; ++i) {
    std::copy_n(centres.ptr<float>(i), 128, vocabulary.words.row(i).data());
  }
  vocabulary.trained_on_images = trained_on_images;
  return vocabulary;
}

std::vector<int> AssignWords(const Descriptors& descriptors,
                             const VisualVocabulary& vocabulary) {
  std::vector<int> words(descriptors.rows(), 0);
  if (descriptors.rows() == 0) return words;
  if (vocabulary.empty()) throw std::invalid_argument("empty vocabulary");
  const cv::Mat centres(static_cast<int>(vocabulary.words.rows()), 128, CV_32F,
                        const_cast<float*>(vocabulary.words.data()));
  std::vector<cv::DMatch> nearest;
  cv::BFMatcher(cv::NORM_L2).match(ToFloatMat(descriptors), centres, nearest);
  for (const cv::DMatch& m : nearest) words[m.queryIdx] = m.trainIdx;
  return words;
}

}  // namespace vantage
