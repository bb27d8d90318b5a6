// The clustered mapper's results kept in the workspace
// (pipeline/stages/cluster_model_store.h): read back, they merge into the
// model the in-memory results give, bit for bit, with nothing mapped
// again; another input or other options find nothing; a damaged file is
// refused by name.
#include "pipeline/stages/cluster_model_store.h"

#include <gtest/gtest.h>

#include <atomic>
#include <filesystem>
#include <fstream>

#include "pipeline/base/error.h"
#include "pipeline/sfm/clustered_mapper.h"
#include "tests/support/synthetic_street.h"
#include "tests/support/temp_dir.h"

namespace vantage {
namespace {

namespace fs = std::filesystem;

SyntheticMapperData Street(int images) {
  return testing::SyntheticStreet(images, 3);
}

void ExpectSameModel(const Reconstruction& a, const Reconstruction& b) {
  ASSERT_EQ(a.images().size(), b.images().size());
  for (const auto& [id, image] : a.images()) {
    const Image& other = b.image(id);
    EXPECT_EQ(image.name, other.name);
    EXPECT_EQ(image.pose.params, other.pose.params) << image.name;
    ASSERT_EQ(image.observations.size(), other.observations.size());
    for (size_t i = 0; i < image.observations.size(); ++i) {
      EXPECT_EQ(image.observations[i].point3d_id,
                other.observations[i].point3d_id);
    }
  }
  ASSERT_EQ(a.points().size(), b.points().size());
  auto p = b.points().begin();
  for (const auto& [id, point] : a.points()) {
    EXPECT_EQ(id, p->first);
    EXPECT_EQ(point.xyz, p->second.xyz);
    ASSERT_EQ(point.track.size(), p->second.track.size());
    ++p;
  }
  for (const auto& [id, camera] : a.cameras()) {
    EXPECT_EQ(camera.params, b.camera(id).params);
  }
}

TEST(ClusterModelStore, ResultsReadBackMergeBitForBitAsInMemory) {
  const SyntheticMapperData data = Street(200);
  const testing::ScopedTempDir dir("cluster-store");
  const fs::path ws = dir.path();
  const ClusterModelStore store(ws.string(), data.input, "options");
  GlobalMapperOptions global;
  global.cluster_images = 70;
  MapperOptions options;
  options.ba_threads = 2;

  MapperCallbacks keep;
  keep.on_cluster_mapped = [&](const std::vector<ImageId>& c,
                               const MapperResult& r) { store.Keep(c, r); };
  const MapperResult in_memory =
      RunClusteredMapper(data.input, options, global, keep);
  ASSERT_EQ(in_memory.cluster_images.size(), 3u);
  size_t files = 0;
  for (const auto& entry : fs::directory_iterator(ws / "clusters")) {
    files += entry.path().extension() == ".bin";
  }
  EXPECT_EQ(files, 3u);

  MapperCallbacks find;
  std::atomic<int> mapped_again{0};
  find.find_cluster_result = [&](const std::vector<ImageId>& c) {
    return store.Find(c);
  };
  find.on_cluster_mapped = [&](const std::vector<ImageId>&,
                               const MapperResult&) { ++mapped_again; };
  const MapperResult read_back =
      RunClusteredMapper(data.input, options, global, find);
  EXPECT_EQ(mapped_again, 0);
  ASSERT_EQ(in_memory.models.size(), 1u);
  ASSERT_EQ(read_back.models.size(), 1u);
  EXPECT_EQ(read_back.models[0].reconstruction.NumRegisteredImages(), 200u);
  ExpectSameModel(in_memory.models[0].reconstruction,
                  read_back.models[0].reconstruction);
  EXPECT_EQ(in_memory.models[0].final_ba.final_cost,
            read_back.models[0].final_ba.final_cost);

  // Another cluster's images, other options, another input: nothing.
  const std::vector<std::vector<ImageId>> clusters =
      ClustersToMap(data.input, options, global);
  std::vector<ImageId> fewer = clusters[0];
  fewer.pop_back();
  EXPECT_FALSE(store.Find(fewer).has_value());
  EXPECT_FALSE(ClusterModelStore(ws.string(), data.input, "other options")
                   .Find(clusters[0])
                   .has_value());
  MapperInput one_pair_less = data.input;
  one_pair_less.pairs.pop_back();
  EXPECT_FALSE(ClusterModelStore(ws.string(), one_pair_less, "options")
                   .Find(clusters[0])
                   .has_value());

  // A damaged file: refused by name, not taken for a result.
  const std::string path = store.PathFor(clusters[0]);
  fs::resize_file(path, fs::file_size(path) / 2);
  try {
    store.Find(clusters[0]);
    ADD_FAILURE() << "a truncated result was read";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace vantage
