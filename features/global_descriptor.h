// An image's global descriptor: VLAD (Jegou et al. 2010) of its own SIFT
// descriptors over a visual vocabulary, with intra-normalisation
// (Arandjelovic and Zisserman, "All about VLAD", 2013).
//
// Why VLAD and not a bag of words with tf-idf: a bag of words needs a
// vocabulary of 10^5-10^6 words to tell images apart, trained on millions
// of descriptors, more than a folder of tens or hundreds of photos holds;
// VLAD keeps, per word, the sum of the descriptors' offsets from it, so 64
// words trained on the folder's own sample in seconds already separate
// scenes. Intra-normalisation (each word's sum scaled to unit length)
// stops repeated structure (windows, tiles, foliage), which puts many
// descriptors on one word, from dominating the similarity.
#pragma once

#include <Eigen/Core>

#include "features/feature_types.h"
#include "features/visual_vocabulary.h"

namespace vantage {

// words x 128 values, unit length (all zero when there are no
// descriptors). The dot product of two is their cosine similarity.
Eigen::VectorXf ComputeVlad(const Descriptors& descriptors,
                            const VisualVocabulary& vocabulary);

}  // namespace vantage
