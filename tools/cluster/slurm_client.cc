#include "tools/cluster/slurm_client.h"

#include <sys/wait.h>

#include <cstdio>
#include <sstream>

#include "pipeline/base/error.h"

namespace vantage::cluster {

std::string RunShell(const std::string& command) {
  FILE* pipe = popen((command + " 2>&1").c_str(), "r");
  if (pipe == nullptr) {
    throw ReconstructionFailure("slurm: cannot run " + command);
  }
  std::string output;
  char buffer[4096];
  while (fgets(buffer, sizeof buffer, pipe) != nullptr) output += buffer;
  const int status = pclose(pipe);
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    while (!output.empty() && output.back() == '\n') output.pop_back();
    throw ReconstructionFailure("slurm: `" + command + "` failed: " + output);
  }
  return output;
}

std::string ShellQuote(const std::string& text) {
  std::string quoted = "'";
  for (char c : text) {
    if (c == '\'') {
      quoted += "'\\''";
    } else {
      quoted += c;
    }
  }
  return quoted + "'";
}

std::string Submit(const std::string& sbatch_arguments,
                   const std::string& script) {
  std::string out = RunShell("sbatch --parsable " + sbatch_arguments + " " +
                             ShellQuote(script));
  // "ID" or "ID;CLUSTER"
  const size_t end = out.find_first_of(";\n");
  return out.substr(0, end);
}

TaskState ParseTaskState(const std::string& state) {
  if (state == "PENDING" || state == "REQUEUED" || state == "REQUEUE_HOLD" ||
      state == "REQUEUE_FED" || state == "SUSPENDED" ||
      state == "RESV_DEL_HOLD" || state == "SPECIAL_EXIT") {
    return TaskState::kPending;
  }
  if (state == "RUNNING" || state == "CONFIGURING" || state == "COMPLETING" ||
      state == "RESIZING" || state == "STAGE_OUT" || state == "SIGNALING") {
    return TaskState::kRunning;
  }
  if (state == "COMPLETED") return TaskState::kDone;
  if (state == "FAILED" || state == "CANCELLED" || state == "TIMEOUT" ||
      state == "NODE_FAIL" || state == "PREEMPTED" || state == "BOOT_FAIL" ||
      state == "DEADLINE" || state == "OUT_OF_MEMORY") {
    return TaskState::kFailed;
  }
  return TaskState::kUnknown;
}

namespace {

// The value of `key=` in one line of `scontrol show job -o`.
std::string Field(const std::string& line, const std::string& key) {
  const std::string needle = " " + key + "=";
  size_t at = (" " + line).find(needle);
  if (at == std::string::npos) return "";
  at += needle.size() - 1;
  const size_t end = line.find(' ', at);
  return line.substr(at,
                     end == std::string::npos ? std::string::npos : end - at);
}

}  // namespace

std::map<int, TaskState> TaskStates(const std::string& job_id) {
  std::map<int, TaskState> states;
  std::string out;
  try {
    out = RunShell("scontrol show job -o " + ShellQuote(job_id));
  } catch (const ReconstructionFailure&) {
    return states;  // "Invalid job id": Slurm has forgotten it
  }
  std::istringstream lines(out);
  std::string line;
  while (std::getline(lines, line)) {
    if (line.find("JobId=") == std::string::npos) continue;
    const TaskState state = ParseTaskState(Field(line, "JobState"));
    std::string tasks = Field(line, "ArrayTaskId");
    if (tasks.empty()) tasks = "0";
    tasks = tasks.substr(0, tasks.find('%'));  // "4-7%2": at most 2 at once
    std::istringstream ranges(tasks);
    std::string range;
    while (std::getline(ranges, range, ',')) {
      int first = 0, last = 0;
      const int n = std::sscanf(range.c_str(), "%d-%d", &first, &last);
      if (n < 1) continue;
      if (n == 1) last = first;
      for (int t = first; t <= last; ++t) states[t] = state;
    }
  }
  return states;
}

}  // namespace vantage::cluster
