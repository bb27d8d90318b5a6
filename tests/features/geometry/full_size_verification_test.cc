// fountain-P11's verified relative poses against the ground truth at the
// extraction defaults users get (full size: 3072x2048 is under 3200 px).
#include <gtest/gtest.h>

#include "features/extraction/sift_extractor.h"
#include "tests/support/fountain_pairs.h"
#include "tests/support/strecha_data.h"

namespace vantage {
namespace {

TEST(FullSizeFountainVerification, RelativePosesAgreeWithGroundTruth) {
  if (!testing_data::HaveStrecha("fountain-P11")) {
    GTEST_SKIP() << "fountain-P11 not found under " VANTAGE_SHARED_DATASETS;
  }
  const SiftOptions defaults;
  testing_data::CheckFountainPairs(defaults.max_image_size,
                                   defaults.max_features);
}

}  // namespace
}  // namespace vantage
