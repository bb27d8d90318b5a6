// Retrieval on a synthetic world with known overlaps
// (tests/support/synthetic_views.h): three unrelated scenes of ten images,
// with both global descriptors (a bag of words with tf-idf, VLAD).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>
#include <string>

#include "features/retrieval/global_descriptor.h"
#include "features/retrieval/image_retrieval.h"
#include "features/retrieval/visual_vocabulary.h"
#include "tests/support/synthetic_views.h"

namespace vantage {
namespace {

using testing::MakeRingWorld;
using testing::RingDistance;
using testing::RingWorldOptions;

Descriptors TrainingSample(const std::vector<Descriptors>& images,
                           int per_image) {
  Descriptors sample(per_image * images.size(), 128);
  for (size_t i = 0; i < images.size(); ++i) {
    sample.middleRows(i * per_image, per_image) =
        SampleDescriptorRows(images[i], per_image);
  }
  return sample;
}

// Both kinds of global descriptor, each on its own vocabulary: VLAD on 32
// words, a bag of words on 1,024: more words than an image has
// descriptors (750), or every image holds every word and the idf says
// nothing (with 256 words, images sharing 10% of their points are ranked
// below unrelated ones).
int WordsFor(GlobalDescriptorKind kind) {
  return kind == GlobalDescriptorKind::kVlad ? 32 : 1024;
}

GlobalDescriptorMatrix Describe(const std::vector<Descriptors>& images,
                                const VisualVocabulary& vocabulary,
                                GlobalDescriptorKind kind) {
  const Eigen::Index dims = kind == GlobalDescriptorKind::kVlad
                                ? vocabulary.words.rows() * 128
                                : vocabulary.words.rows();
  GlobalDescriptorMatrix m(images.size(), dims);
  for (size_t i = 0; i < images.size(); ++i) {
    m.row(i) = kind == GlobalDescriptorKind::kVlad
                   ? ComputeVlad(images[i], vocabulary).transpose()
                   : ComputeWordCounts(images[i], vocabulary).transpose();
  }
  return kind == GlobalDescriptorKind::kVlad ? m : TfIdfFromWordCounts(m);
}

class RetrievalTest : public ::testing::TestWithParam<GlobalDescriptorKind> {
 protected:
  static void SetUpTestSuite() {
    images_ = new std::vector<Descriptors>(MakeRingWorld(RingWorldOptions()));
    for (GlobalDescriptorKind kind :
         {GlobalDescriptorKind::kBagOfWords, GlobalDescriptorKind::kVlad}) {
      VocabularyOptions options;
      options.num_words = WordsFor(kind);
      options.max_iterations = 10;  // the test's time; words settle by then
      vocabularies_[static_cast<int>(kind)] = new VisualVocabulary(
          TrainVocabulary(TrainingSample(*images_, 200), options, 30));
    }
  }
  static void TearDownTestSuite() {
    delete images_;
    for (VisualVocabulary*& v : vocabularies_) {
      delete v;
      v = nullptr;
    }
  }
  static const VisualVocabulary& Vocabulary(GlobalDescriptorKind kind) {
    return *vocabularies_[static_cast<int>(kind)];
  }
  static std::vector<Descriptors>* images_;
  static VisualVocabulary* vocabularies_[2];
};
std::vector<Descriptors>* RetrievalTest::images_ = nullptr;
VisualVocabulary* RetrievalTest::vocabularies_[2] = {nullptr, nullptr};

TEST_P(RetrievalTest, ReturnsEachImagesTrueNeighboursFirst) {
  const RingWorldOptions world;
  const GlobalDescriptorMatrix global =
      Describe(*images_, Vocabulary(GetParam()), GetParam());
  for (Eigen::Index i = 0; i < global.rows(); ++i) {
    EXPECT_NEAR(global.row(i).norm(), 1.0f, 1e-5f);
  }
  const auto neighbours = RetrieveNearestImages(global, 4, 2);
  ASSERT_EQ(neighbours.size(), images_->size());
  for (int image = 0; image < static_cast<int>(images_->size()); ++image) {
    // The images sharing points: ring distance 1 and 2, four of them, the
    // two at distance 1 (20% shared) before those at 2 (10%).
    ASSERT_EQ(neighbours[image].size(), 4u);
    for (size_t r = 0; r < 4; ++r) {
      EXPECT_EQ(RingDistance(world, image, neighbours[image][r].image),
                r < 2 ? 1 : 2)
          << "image " << image << " rank " << r;
      if (r > 0) {
        EXPECT_GE(neighbours[image][r - 1].similarity,
                  neighbours[image][r].similarity);
      }
    }
  }
}

TEST_P(RetrievalTest, UnrelatedScenesAreLessSimilarThanAnyOverlap) {
  const RingWorldOptions world;
  const GlobalDescriptorMatrix global =
      Describe(*images_, Vocabulary(GetParam()), GetParam());
  const Eigen::MatrixXf similarity = global * global.transpose();
  float worst_overlap = 1, best_unrelated = -1;
  for (int a = 0; a < similarity.rows(); ++a) {
    for (int b = 0; b < similarity.cols(); ++b) {
      const int d = RingDistance(world, a, b);
      if (d < 0) best_unrelated = std::max(best_unrelated, similarity(a, b));
      if (d == 1 || d == 2) {
        worst_overlap = std::min(worst_overlap, similarity(a, b));
      }
    }
  }
  EXPECT_GT(worst_overlap, best_unrelated + 0.05f);
}

INSTANTIATE_TEST_SUITE_P(
    BothDescriptors, RetrievalTest,
    ::testing::Values(GlobalDescriptorKind::kBagOfWords,
                      GlobalDescriptorKind::kVlad),
    [](const ::testing::TestParamInfo<GlobalDescriptorKind>& info) {
      return std::string(ToString(info.param));
    });

TEST(TfIdfTest, RareWordsWeighMoreAndCommonWordsNothing) {
  // Word 0 in every image, word 1 in two of four, word 2 in one.
  GlobalDescriptorMatrix counts(4, 3);
  counts << 5, 1, 1,  //
      5, 1, 0,        //
      5, 0, 0,        //
      0, 0, 0;
  counts(3, 0) = 2;
  const GlobalDescriptorMatrix tfidf = TfIdfFromWordCounts(counts);
  // Image 0: tf (5, 1, 1) / 7, idf (0, log 2, log 4): unit (0, 1, 2)/sqrt 5.
  EXPECT_NEAR(tfidf(0, 0), 0.0f, 1e-6f);
  EXPECT_NEAR(tfidf(0, 1), 1 / std::sqrt(5.0f), 1e-6f);
  EXPECT_NEAR(tfidf(0, 2), 2 / std::sqrt(5.0f), 1e-6f);
  EXPECT_NEAR(tfidf(1, 1), 1.0f, 1e-6f);
  // Only the common word: nothing to tell it by, all zero.
  EXPECT_EQ(tfidf.row(2).norm(), 0.0f);
  EXPECT_EQ(tfidf.row(3).norm(), 0.0f);
  const VisualVocabulary two{WordMatrix::Ones(2, 128), 1};
  EXPECT_EQ(ComputeWordCounts(Descriptors::Zero(3, 128), two).sum(), 3.0f);
  EXPECT_EQ(GlobalDescriptorKindFromName("bow"),
            GlobalDescriptorKind::kBagOfWords);
  EXPECT_FALSE(GlobalDescriptorKindFromName("tree").has_value());
}

TEST(VocabularyTest, TrainingIsDeterministicAndWordsAreNearest) {
  const std::vector<Descriptors> images = MakeRingWorld(RingWorldOptions());
  VocabularyOptions options;
  options.num_words = 32;
  const VisualVocabulary vlad =
      TrainVocabulary(TrainingSample(images, 200), options, 30);
  const VisualVocabulary again =
      TrainVocabulary(TrainingSample(images, 200), options, 30);
  EXPECT_EQ(again.words, vlad.words);
  EXPECT_EQ(again.trained_on_images, 30);
  const Descriptors& d = images[3];
  const std::vector<int> words = AssignWords(d, vlad);
  for (Eigen::Index r = 0; r < d.rows(); r += 37) {
    Eigen::Index best = 0;
    (vlad.words.rowwise() - d.row(r).cast<float>())
        .rowwise()
        .squaredNorm()
        .minCoeff(&best);
    EXPECT_EQ(words[r], best) << "row " << r;
  }
}

TEST(RetrievalEdgeTest, SmallInputs) {
  GlobalDescriptorMatrix three = GlobalDescriptorMatrix::Zero(3, 4);
  three(0, 0) = three(1, 1) = three(2, 0) = 1;
  const auto n = RetrieveNearestImages(three, 5, 1);
  ASSERT_EQ(n[0].size(), 2u);  // k capped at n - 1
  EXPECT_EQ(n[0][0].image, 2);
  EXPECT_EQ(n[1][0].image, 0);  // equal similarity: lower index first
  EXPECT_THROW(RetrieveNearestImages(three, 0, 1), std::invalid_argument);
  const VisualVocabulary two{WordMatrix::Ones(2, 128), 1};
  EXPECT_EQ(ComputeVlad(Descriptors(0, 128), two).norm(), 0.0f);
  EXPECT_EQ(SampleDescriptorRows(Descriptors::Zero(10, 128), 4).rows(), 4);
  EXPECT_EQ(SampleDescriptorRows(Descriptors::Zero(3, 128), 4).rows(), 3);
  EXPECT_THROW(TrainVocabulary(Descriptors(0, 128), VocabularyOptions(), 1),
               std::invalid_argument);
}

}  // namespace
}  // namespace vantage
