// GPS and sequence neighbours on synthetic metadata with known answers.
#include "features/retrieval/metadata_neighbours.h"

#include <gtest/gtest.h>

#include <cmath>

namespace vantage {
namespace {

using P = std::pair<int, int>;

bool Has(const IndexPairs& pairs, int a, int b) {
  return std::find(pairs.begin(), pairs.end(),
                   P(std::min(a, b), std::max(a, b))) != pairs.end();
}

TEST(GpsNeighboursTest, GroundDistanceOfKnownOffsets) {
  // One arc second of latitude is 30.9 m; of longitude at 60 degrees, half.
  const GpsPosition a{60, 10};
  EXPECT_NEAR(GroundDistanceMeters(a, {60 + 1.0 / 3600, 10}), 30.88, 0.05);
  EXPECT_NEAR(GroundDistanceMeters(a, {60, 10 + 1.0 / 3600}), 15.44, 0.05);
  EXPECT_NEAR(GroundDistanceMeters({0, 179.9999}, {0, -179.9999}), 22.2, 0.1);
}

TEST(GpsNeighboursTest, NearestPositionsAndNothingForImagesWithout) {
  // A street walked east, one image every ~10 m, image 3 without GPS and
  // two far-away images (another town) at the end.
  std::vector<std::optional<GpsPosition>> positions;
  for (double step : {0.0, 1.0, 2.0, 3.0, 3.8, 5.0, 6.0, 7.0}) {
    positions.push_back(GpsPosition{55.7, 13.19 + step * 0.00016});
  }
  positions[3].reset();
  positions.push_back(GpsPosition{48.0, 2.0});
  positions.push_back(GpsPosition{48.0001, 2.0});
  const IndexPairs pairs = GpsNeighbourPairs(positions, 2);
  for (const auto& [a, b] : pairs) {
    EXPECT_NE(a, 3);
    EXPECT_NE(b, 3);
    EXPECT_LT(a, b);
  }
  EXPECT_TRUE(Has(pairs, 0, 1));
  EXPECT_TRUE(Has(pairs, 0, 2));
  EXPECT_FALSE(Has(pairs, 0, 4));
  EXPECT_TRUE(Has(pairs, 2, 4));  // across the image without GPS
  EXPECT_TRUE(Has(pairs, 8, 9));
  // The far pair's second neighbour is the street's end nearest to it
  // (the west end, image 0), nothing else of the street.
  for (const auto& [a, b] : pairs) {
    if (b >= 8 && a < 8) {
      EXPECT_EQ(a, 0);
    }
  }
  EXPECT_TRUE(Has(pairs, 0, 8));
  EXPECT_THROW(GpsNeighbourPairs(positions, 0), std::invalid_argument);
}

TEST(GpsNeighboursTest, RoundedPositionsTieToTheNearestInNameOrder) {
  // Every image rounded to one position: the neighbours are the adjacent
  // ones in list order, not an arbitrary subset.
  std::vector<std::optional<GpsPosition>> positions(6, GpsPosition{55.7, 13.2});
  const IndexPairs pairs = GpsNeighbourPairs(positions, 2);
  EXPECT_TRUE(Has(pairs, 0, 1));
  EXPECT_TRUE(Has(pairs, 0, 2));
  EXPECT_TRUE(Has(pairs, 2, 3));
  EXPECT_FALSE(Has(pairs, 0, 5));
}

TEST(SequenceNeighboursTest, NumberedNamesInSeriesAndRuns) {
  const std::vector<std::string> names = {
      "a/IMG_0001.JPG", "a/IMG_0002.JPG", "a/IMG_0003.JPG", "a/IMG_0004.JPG",
      // The counter jumped: another take.
      "a/IMG_0090.JPG", "a/IMG_0091.JPG",
      // Another series in another folder, numbered every 10th frame.
      "b/frame010.png", "b/frame020.png", "b/frame030.png", "notes.jpg"};
  const IndexPairs pairs = NameSequencePairs(names, 2);
  EXPECT_TRUE(Has(pairs, 0, 1));
  EXPECT_TRUE(Has(pairs, 0, 2));
  EXPECT_FALSE(Has(pairs, 0, 3));  // beyond the overlap
  EXPECT_FALSE(Has(pairs, 3, 4));  // across the jump
  EXPECT_TRUE(Has(pairs, 4, 5));
  EXPECT_TRUE(Has(pairs, 6, 7));  // a regular step of 10 is a sequence
  EXPECT_TRUE(Has(pairs, 6, 8));
  EXPECT_FALSE(Has(pairs, 5, 6));  // series never mix
  for (const auto& [a, b] : pairs) EXPECT_NE(b, 9);
  EXPECT_EQ(pairs.size(), 5u + 1u + 3u);
  EXPECT_THROW(NameSequencePairs(names, 0), std::invalid_argument);
}

TEST(SequenceNeighboursTest, CaptureTimesPerCameraWithGaps) {
  // Camera 0: a walk, a photo every 4 s, an hour's break, three more.
  // Camera 1: its own clock, interleaved in the list.
  std::vector<std::optional<double>> times;
  std::vector<int> groups;
  for (int i = 0; i < 5; ++i) {
    times.push_back(1000 + 4 * i);
    groups.push_back(0);
  }
  for (int i = 0; i < 3; ++i) {
    times.push_back(5000 + 4 * i);
    groups.push_back(0);
  }
  times.push_back(1002);  // camera 1, close in time to camera 0's walk
  groups.push_back(1);
  times.push_back(1006);
  groups.push_back(1);
  times.push_back(std::nullopt);  // no capture time
  groups.push_back(0);
  const IndexPairs pairs = CaptureTimeSequencePairs(times, groups, 1);
  EXPECT_TRUE(Has(pairs, 0, 1));
  EXPECT_TRUE(Has(pairs, 3, 4));
  EXPECT_FALSE(Has(pairs, 4, 5));  // the hour's break
  EXPECT_TRUE(Has(pairs, 5, 6));
  EXPECT_TRUE(Has(pairs, 8, 9));
  EXPECT_FALSE(Has(pairs, 0, 8));  // other camera's clock
  EXPECT_EQ(pairs.size(), 4u + 2u + 1u);
  EXPECT_THROW(CaptureTimeSequencePairs(times, {0}, 1), std::invalid_argument);
}

TEST(SequenceNeighboursTest, BurstsDoNotBreakOnEveryPause) {
  // A burst a second apart with an 8 s pause: 8 s is more than 3x the
  // median gap but under 10 s, so one run.
  const std::vector<std::optional<double>> times = {0, 1, 2, 10, 11};
  const IndexPairs pairs = CaptureTimeSequencePairs(times, {0, 0, 0, 0, 0}, 1);
  EXPECT_TRUE(Has(pairs, 2, 3));
  EXPECT_EQ(pairs.size(), 4u);
}

}  // namespace
}  // namespace vantage
