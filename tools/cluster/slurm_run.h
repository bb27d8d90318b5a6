// `vantage reconstruct IMAGES -o OUT --slurm`: the run as Slurm jobs on
// the engine's own stages (pipeline/stages/cluster_task.h), chained by
// dependencies:
//   features   array of N tasks, `--cluster-task features:I/N`
//   select     afterok:features  (merge, select and store the pairs)
//   match      array of N tasks, afterok:select
//   with --mapper clustered on a folder larger than a cluster:
//   prepare    afterok:match     (merge, the rest of matching)
//   cluster    array of K tasks, afterok:prepare, one core each (a
//              cluster's global mapper is single-threaded); K bounds the
//              partition's clusters from the folder's size
//   finish     afterok:match or afterok:cluster (merge, the rest of
//              matching, mapping or the clusters' merge, the outputs)
// Each task's script retries the command in its allocation (a killed
// process resumes from its shard), jobs are submitted with --requeue (a
// preempted task starts again, from its shard), and, while it waits, this
// process resubmits a task that failed or was cancelled, up to --retries
// times, and moves the next stage's dependency onto the resubmission;
// past that it cancels what is left and stops with the task's log and its
// last line. The job ids and scripts are kept in WORKSPACE/slurm
// (run.json), which `vantage status` reads; the logs in WORKSPACE/logs.
#pragma once

#include <ostream>
#include <string>
#include <vector>

namespace vantage::cluster {

struct SlurmRunOptions {
  std::string vantage;  // the program every job runs
  // `reconstruct` and its arguments as given, without the --slurm ones;
  // each task appends its --cluster-task.
  std::vector<std::string> arguments;
  std::string workspace;  // resolved (OUT.workspace by default)
  std::string output_dir;
  bool overwrite = false;
  int shards = 8;  // tasks per array
  // --mapper clustered: cluster tasks (ClusterTaskBound); 0: mapping is
  // part of the finish job.
  int cluster_tasks = 0;
  std::string sbatch_arguments;  // --slurm-args, given to every sbatch
  int retries = 2;
  bool wait = true;
  bool quiet = false;
  double poll_seconds = 2;
};

// Submits the jobs and prints their ids; with `wait`, follows them to the
// end (a line per change: N of M tasks done per stage, with the time) and
// throws ReconstructionFailure when a task fails past its retries.
void RunOnSlurm(const SlurmRunOptions& options, std::ostream& log);

// `vantage status WORKSPACE`: where the workspace's last Slurm run stands,
// stage by stage, with the logs of failed tasks; or, without one, which
// shards are finished.
void PrintRunStatus(const std::string& workspace, std::ostream& out);

}  // namespace vantage::cluster
