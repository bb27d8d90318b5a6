#include "features/global_descriptor.h"

namespace vantage {

Eigen::VectorXf ComputeVlad(const Descriptors& descriptors,
                            const VisualVocabulary& vocabulary) {
  const Eigen::Index num_words = vocabulary.words.rows();
  WordMatrix sums = WordMatrix::Zero(num_words, 128);
  const std::vector<int> words = AssignWords(descriptors, vocabulary);
  for (Eigen::Index i = 0; i < descriptors.rows(); ++i) {
    sums.row(words[i]) +=
        descriptors.row(i).cast<float>() - vocabulary.words.row(words[i]);
  }
  for (Eigen::Index w = 0; w < num_words; ++w) {
    const float norm = sums.row(w).norm();
    if (norm > 0) sums.row(w) /= norm;
  }
  Eigen::VectorXf vlad =
      Eigen::Map<const Eigen::VectorXf>(sums.data(), sums.size());
  const float norm = vlad.norm();
  if (norm > 0) vlad /= norm;
  return vlad;
}

}  // namespace vantage
