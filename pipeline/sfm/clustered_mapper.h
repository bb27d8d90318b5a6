// `--mapper clustered`: the view graph cut into overlapping clusters
// (pipeline/global/view_graph_partition.h), each cluster mapped by the
// global mapper on its own (in parallel threads here; as its own job on a
// cluster), then the clusters' models merged by the 3D points of their
// shared images (a robust similarity: RANSAC on the shared points, judged
// in pixels, model_alignment.h) and the merged model refined by one final
// bundle adjustment, as the incremental mapper merges models. With fewer
// images than a cluster holds, it is the global mapper.
#pragma once

#include "pipeline/sfm/global_mapper.h"

namespace vantage {

// MapperResult::cluster_images and cluster_overlap_images say how the
// work was cut.
MapperResult RunClusteredMapper(const MapperInput& input,
                                const MapperOptions& options,
                                const GlobalMapperOptions& global,
                                const MapperCallbacks& callbacks = {});

}  // namespace vantage
