#include "tools/cluster/slurm_run.h"

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <thread>

#include "pipeline/base/error.h"
#include "pipeline/base/stopwatch.h"
#include "tools/cluster/slurm_client.h"

namespace vantage::cluster {
namespace {

namespace fs = std::filesystem;

// One submission: a job id and the tasks it runs (an array's indices; 0
// for a single job).
struct Submission {
  std::string job;
  std::vector<int> tasks;
};

struct Stage {
  std::string name;
  bool array = false;
  int count = 1;  // tasks
  std::string script;
  std::vector<Submission> submissions;  // the first, then resubmissions
  std::map<int, int> retries_used;
  std::map<int, TaskState> state;  // latest known, by task

  std::string LogPath(const std::string& workspace, int task) const {
    return (fs::path(workspace) / "logs" /
            (array ? name + "-" + std::to_string(task) + ".log"
                   : name + ".log"))
        .string();
  }
  // The submission that runs `task` now: the latest that covers it.
  const Submission* Current(int task) const {
    for (auto it = submissions.rbegin(); it != submissions.rend(); ++it) {
      for (int t : it->tasks) {
        if (t == task) return &*it;
      }
    }
    return nullptr;
  }
  // Slurm's dependency on this stage having succeeded: afterok on every
  // submission none of whose tasks was resubmitted, afterany on the
  // others (they ended; their failed tasks run again in the later ones).
  std::string Dependency() const {
    std::string ok, any;
    for (const Submission& s : submissions) {
      bool superseded = false;
      for (int t : s.tasks) superseded |= Current(t) != &s;
      (superseded ? any : ok) += ":" + s.job;
    }
    std::string d;
    if (!ok.empty()) d += "afterok" + ok;
    if (!any.empty())
      d += (d.empty() ? "" : ",") + std::string("afterany") + any;
    return d;
  }
  // Each task's state from the submission that runs it now; a state Slurm
  // no longer knows keeps the last one seen.
  void Refresh() {
    for (const Submission& s : submissions) {
      const std::map<int, TaskState> states = TaskStates(s.job);
      for (int t : s.tasks) {
        if (Current(t) != &s) continue;
        auto it = states.find(array ? t : 0);
        if (it != states.end() && it->second != TaskState::kUnknown) {
          state[t] = it->second;
        }
      }
    }
  }
  int Count(TaskState s) const {
    int n = 0;
    for (int t = 0; t < count; ++t) {
      auto it = state.find(t);
      n += (it == state.end() ? TaskState::kPending : it->second) == s;
    }
    return n;
  }
};

// How the job scripts' own lines in a task's log begin.
constexpr const char* kScriptNote = "slurm-task:";

// The last non-empty line of a task's log that the command wrote, not
// its script: the task's error.
std::string LastLine(const std::string& path) {
  std::ifstream in(path);
  std::string line, last;
  while (std::getline(in, line)) {
    if (line.find_first_not_of(" \t\r") != std::string::npos &&
        line.rfind(kScriptNote, 0) != 0) {
      last = line;
    }
  }
  return last.empty() ? "(empty log)" : last;
}

// The job script of one stage: the task's command, retried in the
// allocation (a killed process resumes from its shard).
std::string WriteScript(const SlurmRunOptions& o, const std::string& name,
                        const std::string& task) {
  const fs::path path = fs::path(o.workspace) / "slurm" / (name + ".sh");
  std::ostringstream s;
  s << "#!/bin/bash\n"
    << "# Written by `vantage reconstruct --slurm`: one " << name
    << " task, tried up to " << o.retries + 1 << " times in its allocation.\n"
    << "for attempt in $(seq 0 " << o.retries << "); do\n"
    << "  " << ShellQuote(o.vantage);
  for (const std::string& a : o.arguments) s << " " << ShellQuote(a);
  // The task's threads: the CPUs Slurm gave it (the results do not depend
  // on the thread count), unless the command sets them.
  if (std::find(o.arguments.begin(), o.arguments.end(), "--threads") ==
      o.arguments.end()) {
    s << " --threads \"${SLURM_CPUS_ON_NODE:-1}\"";
  }
  s << " --quiet --cluster-task \"" << task << "\" && exit 0\n"
    << "  echo \"" << kScriptNote << " " << name
    << " task attempt $attempt failed (exit $?)\" >&2\n"
    << "done\nexit 1\n";
  const fs::path temporary = path.string() + ".tmp";
  {
    std::ofstream out(temporary);
    out << s.str();
    if (!out) throw IoError(temporary.string() + ": cannot write");
  }
  fs::permissions(temporary, fs::perms::owner_all, fs::perm_options::add);
  fs::rename(temporary, path);
  return path.string();
}

class SlurmRun {
 public:
  SlurmRun(const SlurmRunOptions& options, std::ostream& log)
      : o_(options), log_(log) {}

  void Submit() {
    fs::create_directories(fs::path(o_.workspace) / "slurm");
    fs::create_directories(fs::path(o_.workspace) / "logs");
    const std::string n = std::to_string(o_.shards);
    auto stage = [](const std::string& name, bool array, int count,
                    const std::string& script) {
      Stage s;
      s.name = name;
      s.array = array;
      s.count = count;
      s.script = script;
      return s;
    };
    stages_ = {
        stage("features", true, o_.shards,
              WriteScript(o_, "features",
                          "features:${SLURM_ARRAY_TASK_ID}/" + n)),
        stage("select", false, 1, WriteScript(o_, "select", "select")),
        stage("match", true, o_.shards,
              WriteScript(o_, "match", "match:${SLURM_ARRAY_TASK_ID}/" + n)),
    };
    if (o_.cluster_tasks > 0) {
      const std::string k = std::to_string(o_.cluster_tasks);
      stages_.push_back(
          stage("prepare", false, 1, WriteScript(o_, "prepare", "prepare")));
      stages_.push_back(stage(
          "cluster", true, o_.cluster_tasks,
          WriteScript(o_, "cluster", "cluster:${SLURM_ARRAY_TASK_ID}/" + k)));
    }
    stages_.push_back(
        stage("finish", false, 1, WriteScript(o_, "finish", "finish")));
    std::string after;
    for (Stage& stage : stages_) {
      std::vector<int> all;
      for (int t = 0; t < stage.count; ++t) all.push_back(t);
      const std::string id = SubmitTasks(stage, all, after);
      after = stage.Dependency();
      if (!o_.quiet) {
        log_ << "slurm: " << stage.name << ": job " << id
             << (stage.array ? " (" + std::to_string(stage.count) + " tasks)"
                             : "")
             << "\n";
      }
    }
    Save();
  }

  void Follow() {
    const Stopwatch clock;
    std::string last_line;
    double last_print = -1e9;
    for (;;) {
      bool all_done = true;
      for (size_t k = 0; k < stages_.size(); ++k) {
        Stage& stage = stages_[k];
        stage.Refresh();
        for (int t = 0; t < stage.count; ++t) {
          if (stage.state[t] == TaskState::kFailed) Retry(k, t);
        }
        all_done &= stage.Count(TaskState::kDone) == stage.count;
      }
      const std::string line = ProgressLine();
      if (!o_.quiet &&
          (line != last_line || clock.Seconds() - last_print > 30)) {
        char time[32];
        std::snprintf(time, sizeof time, " (%.0f s)", clock.Seconds());
        log_ << "slurm: " << line << time << "\n" << std::flush;
        last_line = line;
        last_print = clock.Seconds();
      }
      if (all_done) return;
      std::this_thread::sleep_for(
          std::chrono::duration<double>(o_.poll_seconds));
    }
  }

 private:
  std::string SubmitTasks(Stage& stage, const std::vector<int>& tasks,
                          const std::string& after) {
    std::string args = "--requeue --open-mode=append --job-name=vantage-" +
                       stage.name + " " + o_.sbatch_arguments;
    if (!after.empty()) args += " --dependency=" + after;
    // Selection, preparation and mapping are one process each on the
    // whole folder: they get a node of their own and all its cores. A
    // cluster's mapping is single-threaded: one core each, so that a node
    // runs as many clusters as it has cores.
    if (!stage.array) args += " --exclusive";
    if (stage.name == "cluster") args += " --cpus-per-task=1";
    const fs::path logs = fs::path(o_.workspace) / "logs";
    if (stage.array) {
      std::string list;
      if (tasks.size() == static_cast<size_t>(stage.count)) {
        list = "0-" + std::to_string(stage.count - 1);
      } else {
        for (int t : tasks)
          list += (list.empty() ? "" : ",") + std::to_string(t);
      }
      args += " --array=" + list + " --output=" +
              ShellQuote((logs / (stage.name + "-%a.log")).string());
    } else {
      args +=
          " --output=" + ShellQuote((logs / (stage.name + ".log")).string());
    }
    const std::string id = cluster::Submit(args, stage.script);
    stage.submissions.push_back({id, tasks});
    for (int t : tasks) stage.state[t] = TaskState::kPending;
    return id;
  }

  // Task `task` of stage `k` failed: run it again and make the next
  // stage wait for that, or give up.
  void Retry(size_t k, int task) {
    Stage& stage = stages_[k];
    const std::string log = stage.LogPath(o_.workspace, task);
    if (stage.retries_used[task] >= o_.retries) {
      for (size_t later = k + 1; later < stages_.size(); ++later) {
        for (const Submission& s : stages_[later].submissions) {
          try {
            RunShell("scancel " + ShellQuote(s.job));
          } catch (const ReconstructionFailure&) {
          }
        }
      }
      throw ReconstructionFailure(
          "slurm: " + stage.name + " task " + std::to_string(task) +
          " failed " + std::to_string(o_.retries + 1) + " times; log " + log +
          ": " + LastLine(log) +
          " (fix the cause and rerun the same command: finished work is "
          "kept)");
    }
    ++stage.retries_used[task];
    const std::string previous =
        k == 0 ? std::string() : stages_[k - 1].Dependency();
    const std::string id = SubmitTasks(stage, {task}, previous);
    if (!o_.quiet) {
      log_ << "slurm: " << stage.name << " task " << task
           << " failed or was cancelled (log " << log
           << "); resubmitted as job " << id << " (retry "
           << stage.retries_used[task] << " of " << o_.retries << ")\n";
    }
    if (k + 1 < stages_.size()) {
      for (const Submission& s : stages_[k + 1].submissions) {
        RunShell("scontrol update JobId=" + ShellQuote(s.job) +
                 " Dependency=" + stage.Dependency());
      }
    }
    Save();
  }

  std::string ProgressLine() const {
    std::string line;
    for (const Stage& s : stages_) {
      if (!line.empty()) line += "; ";
      line += s.name + " " + std::to_string(s.Count(TaskState::kDone)) + "/" +
              std::to_string(s.count) + " done";
      if (const int r = s.Count(TaskState::kRunning)) {
        line += ", " + std::to_string(r) + " running";
      }
    }
    return line;
  }

  void Save() const {
    nlohmann::json run;
    run["workspace"] = o_.workspace;
    run["output_dir"] = o_.output_dir;
    for (const Stage& s : stages_) {
      nlohmann::json jobs = nlohmann::json::array();
      for (const Submission& sub : s.submissions) {
        jobs.push_back({{"job", sub.job}, {"tasks", sub.tasks}});
      }
      run["stages"].push_back({{"name", s.name},
                               {"array", s.array},
                               {"tasks", s.count},
                               {"submissions", jobs}});
    }
    const fs::path path = fs::path(o_.workspace) / "slurm" / "run.json";
    const fs::path temporary = path.string() + ".tmp";
    std::ofstream(temporary) << run.dump(1) << "\n";
    fs::rename(temporary, path);
  }

  const SlurmRunOptions& o_;
  std::ostream& log_;
  std::vector<Stage> stages_;
};

}  // namespace

void RunOnSlurm(const SlurmRunOptions& options, std::ostream& log) {
  if (options.shards < 1) throw InputError("--shards must be >= 1");
  if (options.retries < 0) throw InputError("--retries must be >= 0");
  std::error_code error;
  if (fs::exists(options.output_dir, error) && !options.overwrite) {
    throw InputError(options.output_dir +
                     ": exists; choose another -o or add --overwrite");
  }
  RunShell("command -v sbatch scontrol");  // a clear error without Slurm
  SlurmRun run(options, log);
  run.Submit();
  if (options.wait) run.Follow();
}

void PrintRunStatus(const std::string& workspace, std::ostream& out) {
  const fs::path path = fs::path(workspace) / "slurm" / "run.json";
  std::ifstream in(path);
  if (!in) {
    // No Slurm run: the shards run by hand or by another scheduler, by
    // whether each wrote its end (a shard's report is written last).
    // The clustered mapper's kept results likewise (a cluster's file
    // appears whole when it is mapped).
    const fs::path shards = fs::path(workspace) / "shards";
    const fs::path clusters = fs::path(workspace) / "clusters";
    std::error_code error;
    const bool has_shards = fs::is_directory(shards, error);
    const bool has_clusters = fs::is_directory(clusters, error);
    if (!has_shards && !has_clusters) {
      throw InputError(workspace + ": no Slurm run recorded (no " +
                       path.string() + "), no shards and no clusters");
    }
    std::vector<std::string> names;
    if (has_shards) {
      for (const auto& entry : fs::directory_iterator(shards)) {
        names.push_back(entry.path().filename().string());
      }
    }
    std::sort(names.begin(), names.end());
    for (const std::string& name : names) {
      const bool finished = fs::exists(shards / name / "report.json", error);
      out << name << ": " << (finished ? "finished" : "not finished") << "\n";
    }
    if (has_clusters) {
      int kept = 0;
      for (const auto& entry : fs::directory_iterator(clusters)) {
        kept += entry.path().extension() == ".bin";
      }
      out << "clusters: " << kept << " mapped (" << clusters.string() << ")\n";
    }
    return;
  }
  nlohmann::json run;
  try {
    run = nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw InputError(path.string() + ": not a run record: " + e.what());
  }
  for (const nlohmann::json& record : run["stages"]) {
    Stage stage;
    stage.name = record["name"];
    stage.array = record["array"];
    stage.count = record["tasks"];
    for (const nlohmann::json& sub : record["submissions"]) {
      stage.submissions.push_back(
          {sub["job"], sub["tasks"].get<std::vector<int>>()});
    }
    for (int t = 0; t < stage.count; ++t) {
      stage.state[t] = TaskState::kUnknown;
    }
    stage.Refresh();
    out << stage.name << ": " << stage.Count(TaskState::kDone) << "/"
        << stage.count << " done";
    if (const int n = stage.Count(TaskState::kRunning)) {
      out << ", " << n << " running";
    }
    if (const int n = stage.Count(TaskState::kPending)) {
      out << ", " << n << " pending";
    }
    if (const int n = stage.Count(TaskState::kUnknown)) {
      out << ", " << n << " no longer known to Slurm";
    }
    out << "\n";
    for (int t = 0; t < stage.count; ++t) {
      if (stage.state[t] != TaskState::kFailed) continue;
      const std::string log = stage.LogPath(workspace, t);
      out << "  task " << t << " failed: " << log << ": " << LastLine(log)
          << "\n";
    }
  }
}

}  // namespace vantage::cluster
