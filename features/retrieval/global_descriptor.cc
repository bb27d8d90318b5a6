#include "features/retrieval/global_descriptor.h"

#include <cmath>

namespace vantage {

const char* ToString(GlobalDescriptorKind kind) {
  return kind == GlobalDescriptorKind::kVlad ? "vlad" : "bow";
}

std::optional<GlobalDescriptorKind> GlobalDescriptorKindFromName(
    const std::string& name) {
  for (GlobalDescriptorKind kind :
       {GlobalDescriptorKind::kBagOfWords, GlobalDescriptorKind::kVlad}) {
    if (name == ToString(kind)) return kind;
  }
  return std::nullopt;
}

VocabularyOptions DefaultVocabularyOptions(GlobalDescriptorKind kind) {
  VocabularyOptions options;
  if (kind == GlobalDescriptorKind::kVlad) {
    options.num_words = 64;
    options.training_descriptors = 32768;
  } else {
    options.num_words = 1024;
    options.training_descriptors = 51200;
    // Each Lloyd iteration is a full assignment of the sample (52 million
    // distances): 10 keep training to tens of seconds on 2 threads, and
    // retrieval needs words that partition the descriptors, not centres
    // converged to the last grey level.
    options.max_iterations = 10;
  }
  return options;
}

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

Eigen::VectorXf ComputeWordCounts(const Descriptors& descriptors,
                                  const VisualVocabulary& vocabulary) {
  Eigen::VectorXf counts = Eigen::VectorXf::Zero(vocabulary.words.rows());
  for (int word : AssignWords(descriptors, vocabulary)) counts(word) += 1;
  return counts;
}

GlobalDescriptorMatrix TfIdfFromWordCounts(
    const GlobalDescriptorMatrix& counts) {
  const Eigen::Index images = counts.rows();
  Eigen::RowVectorXf idf(counts.cols());
  for (Eigen::Index w = 0; w < counts.cols(); ++w) {
    const Eigen::Index holding = (counts.col(w).array() > 0).count();
    idf(w) = holding == 0 ? 0.0f
                          : static_cast<float>(std::log(
                                static_cast<double>(images) / holding));
  }
  GlobalDescriptorMatrix tfidf(images, counts.cols());
  for (Eigen::Index i = 0; i < images; ++i) {
    const float total = counts.row(i).sum();
    if (total <= 0) {
      tfidf.row(i).setZero();
      continue;
    }
    tfidf.row(i) = (counts.row(i) / total).cwiseProduct(idf);
    const float norm = tfidf.row(i).norm();
    if (norm > 0) tfidf.row(i) /= norm;
  }
  return tfidf;
}

}  // namespace vantage
