// The clustered mapper on a synthetic street long enough to be cut: the
// view graph's clusters cover every image, overlap, and hold at most the
// size asked for plus the overlap; the merged model holds every image
// with the poses of the single global model (the truth's noise level).
#include "pipeline/sfm/clustered_mapper.h"

#include <gtest/gtest.h>

#include <map>

#include "pipeline/global/view_graph_partition.h"
#include "tests/support/synthetic_street.h"

namespace vantage {
namespace {

SyntheticMapperData Street(int images) {
  return testing::SyntheticStreet(images, 1);
}

TEST(ViewGraphPartition, CutsIntoOverlappingClustersCoveringEveryImage) {
  const SyntheticMapperData data = Street(300);
  ViewGraphPartitionOptions options;
  options.max_images = 100;
  const auto clusters = PartitionViewGraph(data.input, options);
  ASSERT_EQ(clusters.size(), 3u);
  std::map<ImageId, int> times;
  for (const auto& c : clusters) {
    // METIS balances parts to within 3%; the overlap adds a quarter.
    EXPECT_LE(c.size(), 1.25 * 104);
    for (ImageId id : c) ++times[id];
  }
  EXPECT_EQ(times.size(), data.input.images.size());
  int shared = 0;
  for (const auto& [id, n] : times) shared += n > 1;
  EXPECT_GE(shared, 40);  // each of two cuts shared by ~25 images a side
  EXPECT_EQ(PartitionViewGraph(data.input, options), clusters);  // seeded
  options.max_images = 1000;
  EXPECT_EQ(PartitionViewGraph(data.input, options).size(), 1u);
}

TEST(ClusteredMapper, MergesTheClustersIntoTheSingleModelsPoses) {
  const SyntheticMapperData data = Street(300);
  GlobalMapperOptions global;
  global.cluster_images = 100;
  MapperOptions options;
  options.ba_threads = 2;
  const MapperResult clustered =
      RunClusteredMapper(data.input, options, global);
  EXPECT_EQ(clustered.cluster_images.size(), 3u);
  EXPECT_GT(clustered.cluster_overlap_images, 0u);
  ASSERT_EQ(clustered.models.size(), 1u);
  EXPECT_EQ(clustered.models[0].reconstruction.NumRegisteredImages(), 300u);
  EXPECT_GE(clustered.models[0].merges.size(), 2u);
  const auto eval = EvaluatePoses(
      RegisteredPosesByName(clustered.models[0].reconstruction), data.truth);
  ASSERT_TRUE(eval.has_value());
  std::cout << "clustered street of 300: median " << eval->median_rotation_deg
            << " deg, position "
            << 100 * eval->median_position / eval->scene_extent << "%\n";
  // The single global model's bounds on the same street.
  EXPECT_LT(eval->median_rotation_deg, 0.1);
  EXPECT_LT(eval->median_position, 0.001 * eval->scene_extent);
}

}  // namespace
}  // namespace vantage
