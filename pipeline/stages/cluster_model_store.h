// Each cluster's result of `--mapper clustered`, kept in
// WORKSPACE/clusters: written by a cluster's own job on a cluster
// (cluster_task.h, `--cluster-task cluster:I/K`) or by a run on one
// machine as each cluster is mapped, and found again by the run that
// merges them, so that the merge job maps nothing and a killed run maps
// only the clusters it had not finished.
//
// A result is found only for the same mapper input (features, verified
// pairs, cameras), the same mapper options and the same cluster images:
// its file name is a digest of the three, so a result made before new
// pairs were matched (the connectivity repair) or with other options is
// never taken. The file holds every double exactly, the point ids and the
// next id to give, so a model read back grows exactly as the original:
// the merge of results read back is the merge of results mapped in
// memory, bit for bit.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "pipeline/sfm/incremental_mapper.h"

namespace vantage {

class ClusterModelStore {
 public:
  // `mapper_options`: the mapper options the result depends on, as text
  // (not the thread count: the result does not depend on it).
  ClusterModelStore(const std::string& workspace, const MapperInput& input,
                    const std::string& mapper_options);

  std::string PathFor(const std::vector<ImageId>& cluster) const;
  // nullopt if the cluster has no result yet; throws InputError naming the
  // file if it is not a cluster result (a damaged disk: delete it).
  std::optional<MapperResult> Find(const std::vector<ImageId>& cluster) const;
  // Written to a temporary name and renamed: a result is whole or absent.
  void Keep(const std::vector<ImageId>& cluster,
            const MapperResult& result) const;

 private:
  std::string folder_;
  uint64_t input_digest_ = 0;
};

}  // namespace vantage
