// `--mapper clustered`: the view graph cut into overlapping clusters
// (pipeline/global/view_graph_partition.h), each cluster mapped by the
// global mapper on its own (in parallel threads here; as its own job on a
// cluster: `vantage reconstruct --slurm`, pipeline/stages/cluster_task.h),
// then the clusters' models merged by the 3D points of their shared
// images (a robust similarity: RANSAC on the shared points, judged in
// pixels, model_alignment.h) and the merged model refined by one final
// bundle adjustment, as the incremental mapper merges models. With fewer
// images than a cluster holds, it is the global mapper.
#pragma once

#include "pipeline/sfm/global_mapper.h"

namespace vantage {

// The clusters the clustered mapper maps, each sorted by image id; one
// (every image in a pair) when the folder needs no cut.
std::vector<std::vector<ImageId>> ClustersToMap(
    const MapperInput& input, const MapperOptions& options,
    const GlobalMapperOptions& global);

// One cluster's models, as the clustered mapper makes them: the global
// mapper on the cluster's images, single-threaded (so that a cluster's
// job needs one core, and gives the bits the threads of one machine give).
MapperResult MapCluster(const MapperInput& input,
                        const std::vector<ImageId>& cluster,
                        const MapperOptions& options,
                        const GlobalMapperOptions& global,
                        const MapperCallbacks& callbacks = {});

// MapperResult::cluster_images and cluster_overlap_images say how the
// work was cut. Clusters that callbacks.find_cluster_result knows are
// taken from it; the rest are mapped here, in parallel.
MapperResult RunClusteredMapper(const MapperInput& input,
                                const MapperOptions& options,
                                const GlobalMapperOptions& global,
                                const MapperCallbacks& callbacks = {});

}  // namespace vantage
