// The Slurm commands Vantage runs (sbatch, scontrol, scancel), through the
// shell as a user would, and what it reads back: job ids and the state of
// each task of a job array. No Slurm library: its command line is the
// stable interface across versions and sites.
#pragma once

#include <map>
#include <string>
#include <vector>

namespace vantage::cluster {

// Runs `command` with /bin/sh, returns its stdout; throws
// ReconstructionFailure with the command and its output when it fails.
std::string RunShell(const std::string& command);

// `text` quoted for /bin/sh (single quotes).
std::string ShellQuote(const std::string& text);

// sbatch --parsable ARGS SCRIPT: the job id.
std::string Submit(const std::string& sbatch_arguments,
                   const std::string& script);

enum class TaskState { kPending, kRunning, kDone, kFailed, kUnknown };

// Each array task's state (by task index; a job that is not an array is
// task 0), from `scontrol show job -o JOB`: pending tasks listed as a
// range count as pending. Empty when Slurm no longer knows the job.
std::map<int, TaskState> TaskStates(const std::string& job_id);

// The JobState word of one task, as TaskStates reads it.
TaskState ParseTaskState(const std::string& slurm_state);

}  // namespace vantage::cluster
