// An image's global descriptor, built from its own SIFT descriptors over a
// visual vocabulary (features/retrieval/visual_vocabulary.h), one of two kinds:
//
// - bag of words with tf-idf (Sivic and Zisserman, "Video Google", 2003),
//   the default: each image is its count of descriptors per word, weighted
//   by how rare the word is in the folder (idf) and scaled to unit length.
//   The counts are stored; the idf is applied over the images being
//   matched, so a grown folder re-weights without recomputing any image.
// - VLAD (Jegou et al. 2010) with intra-normalisation (Arandjelovic and
//   Zisserman, "All about VLAD", 2013): per word, the sum of the
//   descriptors' offsets from it, each word's sum scaled to unit length so
//   that repeated structure (windows, tiles, foliage), which puts many
//   descriptors on one word, does not dominate. Fewer words (64) suffice,
//   at 128 values a word.
//
// tools/bench-scale measures both on the shared datasets (README, "Pair
// selection"): which is the default, and why, is stated there.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>

#include "features/retrieval/image_retrieval.h"
#include "features/retrieval/visual_vocabulary.h"
#include "pipeline/model/feature_types.h"

namespace vantage {

enum class GlobalDescriptorKind { kBagOfWords, kVlad };

const char* ToString(GlobalDescriptorKind kind);  // "bow", "vlad"
std::optional<GlobalDescriptorKind> GlobalDescriptorKindFromName(
    const std::string& name);

// The vocabulary each kind is built on. Bag of words: 1,024 words, ~50
// training descriptors a word; VLAD: 64 words, ~500 a word (see
// VocabularyOptions for why those counts).
VocabularyOptions DefaultVocabularyOptions(GlobalDescriptorKind kind);

// words x 128 values, unit length (all zero when there are no
// descriptors). The dot product of two is their cosine similarity.
Eigen::VectorXf ComputeVlad(const Descriptors& descriptors,
                            const VisualVocabulary& vocabulary);

// Descriptors per word: a bag of words' term counts.
Eigen::VectorXf ComputeWordCounts(const Descriptors& descriptors,
                                  const VisualVocabulary& vocabulary);

// Rows of word counts (one image each) to tf-idf rows of unit length:
// tf = count / image's descriptors, idf = log(images / images holding the
// word). A word every image holds weighs nothing; an image without
// descriptors stays all zero.
GlobalDescriptorMatrix TfIdfFromWordCounts(
    const GlobalDescriptorMatrix& counts);

}  // namespace vantage
