#include "pipeline/sfm/clustered_mapper.h"

#include <algorithm>
#include <map>
#include <mutex>
#include <set>

#include "pipeline/base/parallel_for.h"
#include "pipeline/global/view_graph_partition.h"
#include "pipeline/sfm/model_growth.h"

namespace vantage {

std::vector<std::vector<ImageId>> ClustersToMap(
    const MapperInput& input, const MapperOptions& options,
    const GlobalMapperOptions& global) {
  ViewGraphPartitionOptions cut;
  cut.max_images = global.cluster_images;
  cut.overlap = global.cluster_overlap;
  cut.seed = options.seed;
  return PartitionViewGraph(input, cut);
}

MapperResult MapCluster(const MapperInput& input,
                        const std::vector<ImageId>& cluster,
                        const MapperOptions& options,
                        const GlobalMapperOptions& global,
                        const MapperCallbacks& callbacks) {
  // Its adjustments single-threaded (the native solver gives the same
  // bits on any thread count; the global mapper's own steps are kept to
  // one thread so that nothing depends on the core count).
  MapperOptions one_thread = options;
  one_thread.ba_threads = 1;
  GlobalMapperOptions global_one = global;
  global_one.threads = 1;
  const std::set<ImageId> members(cluster.begin(), cluster.end());
  return RunGlobalMapper(RestrictedTo(input, members), one_thread, global_one,
                         callbacks);
}

MapperResult RunClusteredMapper(const MapperInput& input,
                                const MapperOptions& options,
                                const GlobalMapperOptions& global,
                                const MapperCallbacks& callbacks) {
  const std::vector<std::vector<ImageId>> clusters =
      ClustersToMap(input, options, global);
  MapperResult result;
  std::map<ImageId, int> times_in;
  for (const auto& c : clusters) {
    result.cluster_images.push_back(c.size());
    for (ImageId id : c) ++times_in[id];
  }
  for (const auto& [id, n] : times_in) result.cluster_overlap_images += n > 1;
  if (clusters.size() <= 1) {
    internal::Note(callbacks,
                   "mapper: clustered mapper: one cluster (at most " +
                       std::to_string(global.cluster_images) +
                       " images each): the global mapper");
    MapperResult single = RunGlobalMapper(input, options, global, callbacks);
    single.cluster_images = result.cluster_images;
    return single;
  }
  std::string sizes;
  for (const auto& c : clusters) {
    sizes += (sizes.empty() ? "" : ", ") + std::to_string(c.size());
  }
  internal::Note(callbacks, "mapper: clustered mapper: " +
                                std::to_string(clusters.size()) +
                                " clusters of " + sizes + " images, " +
                                std::to_string(result.cluster_overlap_images) +
                                " images in more than one");

  // Each cluster not mapped before on one thread.
  std::mutex note_mutex;
  std::vector<MapperResult> parts(clusters.size());
  std::vector<size_t> to_map;
  for (size_t i = 0; i < clusters.size(); ++i) {
    std::optional<MapperResult> known;
    if (callbacks.find_cluster_result) {
      known = callbacks.find_cluster_result(clusters[i]);
    }
    if (known) {
      parts[i] = std::move(*known);
    } else {
      to_map.push_back(i);
    }
  }
  result.clusters_mapped_before = clusters.size() - to_map.size();
  if (to_map.size() < clusters.size()) {
    internal::Note(callbacks,
                   "mapper: clustered mapper: " +
                       std::to_string(clusters.size() - to_map.size()) +
                       " clusters mapped before (by their own jobs or an "
                       "earlier run), " +
                       std::to_string(to_map.size()) + " to map here");
  }
  ParallelFor(to_map.size(), options.ba_threads, [&](size_t k) {
    const size_t i = to_map[k];
    MapperCallbacks quiet;
    quiet.on_note = [&, i](const std::string& text) {
      if (text.rfind("mapper: global mapper: ", 0) != 0) return;
      const std::lock_guard<std::mutex> lock(note_mutex);
      internal::Note(callbacks, "mapper: cluster " + std::to_string(i) + ": " +
                                    text.substr(8));
    };
    parts[i] = MapCluster(input, clusters[i], options, global, quiet);
    if (callbacks.on_cluster_mapped) {
      callbacks.on_cluster_mapped(clusters[i], parts[i]);
    }
  });

  std::vector<MapperModel> models;
  std::map<ImageId, std::string> failures;
  std::set<ImageId> placed;
  for (size_t i = 0; i < parts.size(); ++i) {
    for (MapperModel& m : parts[i].models) {
      for (ImageId id : m.registration_order) placed.insert(id);
      models.push_back(std::move(m));
    }
    for (const auto& [id, why] : parts[i].unregistered) failures[id] = why;
  }
  // An image another cluster placed is not a failure.
  for (ImageId id : placed) failures.erase(id);
  internal::Note(callbacks, "mapper: clustered mapper: the clusters gave " +
                                std::to_string(models.size()) +
                                " models; merging them");
  const TrackSet tracks = BuildTracks(input);
  internal::MergeModels(input, tracks, options, callbacks, &models, &failures);
  result.num_tracks = tracks.tracks.size();
  result.num_conflicting_matches = tracks.num_conflicting_matches;
  internal::FinishMapperResult(input, options, std::move(models),
                               std::move(failures), "", &result);
  return result;
}

}  // namespace vantage
