// One job of a run split over a cluster (`vantage reconstruct --slurm`,
// tools/cluster/slurm_run.h): the same command line as the one-machine
// run plus `--cluster-task TASK`, so every job sees the same options and
// stores what the one-machine run would. The tasks, in order:
//   features:I/N  shard I of N of the feature extraction (shard_spec.h)
//   select        merge the features shards, select the pairs and store
//                 the ones to match (`vantage match --select-only`)
//   match:I/N     shard I of N of the stored pairs
//   prepare       (--mapper clustered) merge the match shards and run the
//                 matching passes that depend on verified pairs (query
//                 expansion, the focal check): the mapper's input, final
//   cluster:I/K   (--mapper clustered) map cluster I of the view graph's
//                 partition (cluster_model_store.h keeps its result);
//                 K is a bound from the folder's size, and a task past the
//                 clusters the partition made has nothing to do
//   finish        merge the match shards, then the rest of the run on one
//                 node: the matching passes that depend on verified pairs
//                 (query expansion, connectivity repair, the focal
//                 check), mapping (with --mapper clustered, the merge of
//                 the clusters' results) and the outputs
#pragma once

#include <ostream>
#include <string>

#include "pipeline/stages/reconstruct_stage.h"
#include "pipeline/stages/shard_spec.h"

namespace vantage {

struct ClusterTask {
  enum class Kind {
    kFeatures,
    kSelect,
    kMatch,
    kPrepare,
    kCluster,
    kFinish
  } kind = Kind::kFinish;
  ShardSpec shard;  // kFeatures, kMatch; kCluster: cluster I of at most K
};

// Throws InputError naming the text when it is none of the above.
ClusterTask ParseClusterTask(const std::string& text);
std::string ToString(const ClusterTask& task);

// What a cluster run refuses before anything is submitted or written:
// a video (its frames are chosen in one pass, on one machine) or a folder
// without two images. Throws InputError naming the input.
void CheckClusterInput(const std::string& image_dir);

// How many cluster tasks a run submits: 0 unless --mapper clustered; else
// ceil(images / cluster_images) over the folder's images, a bound on the
// partition's parts, which count only images in a verified pair
// (view_graph_partition.h); 0 too when one cluster holds them all (the
// finish job then maps them).
int ClusterTaskCount(const ReconstructOptions& options);

// Runs a features, select, match, prepare or cluster task with `options`
// resolved as RunReconstruction resolves them (the default workspace beside the
// output). A finish task is not run here: it is RunReconstruction with
// merge_shards_first, whose summary the caller prints.
void RunClusterTask(const ReconstructOptions& options, const ClusterTask& task,
                    std::ostream& log);

}  // namespace vantage
