// `vantage reconstruct --slurm` on a throwaway single-node Slurm
// (tools/slurm-local) with the embedded sample: the model equals the
// one-machine run's byte for byte although one features process is killed
// with SIGKILL and one matching task is cancelled with scancel mid-run;
// a task that keeps failing stops the run with its log and its error.
// Skipped, saying why, without root or without slurm-wlm and munge.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <future>
#include <string>
#include <thread>

#include "tests/support/vantage_cli.h"

namespace vantage {
namespace {

namespace fs = std::filesystem;

const std::string kImages =
    std::string(VANTAGE_SOURCE_DIR) + "/datasets/sample/fountain-P11/images";
const std::string kSlurmLocal =
    std::string(VANTAGE_SOURCE_DIR) + "/tools/slurm-local";

std::string Shell(const std::string& command, int* exit_code = nullptr) {
  FILE* pipe = popen((command + " 2>&1").c_str(), "r");
  std::string out;
  char buffer[4096];
  while (pipe != nullptr && fgets(buffer, sizeof buffer, pipe)) out += buffer;
  const int status = pipe != nullptr ? pclose(pipe) : -1;
  if (exit_code) *exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return out;
}

std::string ReadFile(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

class SlurmRun : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = testing::MakeTempDir("slurm");
    int code = 0;
    const std::string out =
        Shell(kSlurmLocal + " start " + (dir_ / "cluster").string(), &code);
    if (code == 3) GTEST_SKIP() << "no local Slurm: " << out;
    // Installed but unable to run here (a container without the rights
    // slurmd needs, say): said with its logs, not taken for a failure of
    // Vantage's.
    if (code != 0) GTEST_SKIP() << "local Slurm did not start: " << out;
    started_ = true;
    setenv("SLURM_CONF", (dir_ / "cluster" / "slurm.conf").c_str(), 1);
  }
  void TearDown() override {
    if (started_) Shell(kSlurmLocal + " stop " + (dir_ / "cluster").string());
    unsetenv("SLURM_CONF");
  }
  fs::path dir_;
  bool started_ = false;
};

TEST_F(SlurmRun, EqualsOneMachineDespiteAKilledAndACancelledTask) {
  const fs::path one = dir_ / "one", out = dir_ / "out";
  const testing::CommandRun single = testing::RunVantage(
      "reconstruct " + kImages + " -o " + one.string() + " --quiet");
  ASSERT_EQ(single.exit_code, 0) << single.output;

  auto run = std::async(std::launch::async, [&] {
    return testing::RunVantage("reconstruct " + kImages + " -o " +
                               out.string() + " --slurm --shards 3");
  });
  // While it runs: SIGKILL the first features process seen, scancel the
  // first matching task seen running.
  bool killed = false, cancelled = false;
  while (run.wait_for(std::chrono::milliseconds(20)) !=
         std::future_status::ready) {
    if (!killed) {
      const std::string pid =
          // This test's own job (its output folder is in the command
          // line); [f]: the pattern does not match this shell's command.
          Shell("pgrep -f -- '" + out.string() +
                " .*--cluster-task [f]eatures:1/3' | head -1");
      if (!pid.empty()) {
        Shell("kill -9 " + pid);
        killed = true;
      }
    }
    if (!cancelled) {
      // This cluster's own queue (SLURM_CONF is this test's).
      const std::string task =
          Shell("squeue -h -n vantage-match -t R -o %i | head -1");
      if (task.find('_') != std::string::npos) {
        Shell("scancel " + task);
        cancelled = true;
      }
    }
  }
  const testing::CommandRun slurm = run.get();
  ASSERT_EQ(slurm.exit_code, 0) << slurm.output;
  ASSERT_TRUE(killed) << "no features process was seen to kill";
  ASSERT_TRUE(cancelled) << "no matching task was seen running to cancel";
  // The killed process was run again in its allocation, the cancelled
  // task resubmitted.
  const fs::path logs = dir_ / "out.workspace" / "logs";
  EXPECT_NE(
      ReadFile(logs / "features-1.log").find("features task attempt 0 failed"),
      std::string::npos)
      << ReadFile(logs / "features-1.log");
  EXPECT_NE(slurm.output.find("failed or was cancelled"), std::string::npos)
      << slurm.output;
  EXPECT_NE(slurm.output.find("resubmitted as job"), std::string::npos)
      << slurm.output;
  // The same model, to the byte.
  const std::string ply = ReadFile(one / "points.ply");
  EXPECT_GT(ply.size(), 10000u);
  EXPECT_EQ(ply, ReadFile(out / "points.ply"));
  EXPECT_EQ(ReadFile(one / "sparse" / "images.txt"),
            ReadFile(out / "sparse" / "images.txt"));
  // `vantage status` sees every stage done.
  const testing::CommandRun status =
      testing::RunVantage("status " + (dir_ / "out.workspace").string());
  EXPECT_EQ(status.exit_code, 0) << status.output;
  EXPECT_NE(status.output.find("match: 3/3 done"), std::string::npos)
      << status.output;
  EXPECT_NE(status.output.find("finish: 1/1 done"), std::string::npos)
      << status.output;
}

// --mapper clustered: each cluster of the view graph is a job of its own
// (an array between the preparation and the finish job, which only merges
// the clusters' results); the model equals the one-machine clustered run's
// byte for byte although one cluster task is requeued mid-run. Clusters of
// 6 cut the sample's 11 images in two.
TEST_F(SlurmRun, ClusteredMappingRunsEachClusterAsItsOwnJob) {
  const fs::path one = dir_ / "one", out = dir_ / "out";
  const std::string clustered = " --mapper clustered --cluster-images 6";
  const testing::CommandRun single = testing::RunVantage(
      "reconstruct " + kImages + " -o " + one.string() + clustered);
  ASSERT_EQ(single.exit_code, 0) << single.output;
  ASSERT_NE(single.output.find("clustered mapper: 2 clusters"),
            std::string::npos)
      << single.output;
  auto run = std::async(std::launch::async, [&] {
    return testing::RunVantage("reconstruct " + kImages + " -o " +
                               out.string() + clustered +
                               " --slurm --shards 2");
  });
  // While it runs: requeue the first cluster task seen running, as a
  // preemption would, and let it start again at once (Slurm holds a
  // requeued job back for a while).
  bool requeued = false;
  while (run.wait_for(std::chrono::milliseconds(20)) !=
         std::future_status::ready) {
    if (requeued) continue;
    const std::string task =
        Shell("squeue -h -n vantage-cluster -t R -o %i | head -1");
    if (task.find('_') == std::string::npos) continue;
    const std::string id = task.substr(0, task.find_first_of(" \n"));
    int code = 0;
    Shell("scontrol requeue " + id, &code);
    if (code != 0) continue;
    requeued = true;
    // Released once Slurm has it pending again (an update while it is
    // still completing is lost, and it would wait its BeginTime).
    for (int i = 0; i < 400; ++i) {
      const std::string state = Shell("squeue -h -j " + id + " -o %T");
      if (state.rfind("PENDING", 0) == 0) {
        Shell("scontrol update JobId=" + id + " StartTime=now");
        break;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
  }
  const testing::CommandRun slurm = run.get();
  ASSERT_EQ(slurm.exit_code, 0) << slurm.output;
  ASSERT_TRUE(requeued) << "no cluster task was seen running to requeue";
  EXPECT_NE(slurm.output.find("slurm: cluster: job"), std::string::npos)
      << slurm.output;
  const fs::path logs = dir_ / "out.workspace" / "logs";
  for (const char* log : {"cluster-0.log", "cluster-1.log"}) {
    EXPECT_NE(ReadFile(logs / log).find(" images, 1 model(s)"),
              std::string::npos)
        << log << ": " << ReadFile(logs / log);
  }
  // The finish job mapped no cluster itself.
  EXPECT_NE(ReadFile(out / "report.json").find("\"mapped_before\": 2"),
            std::string::npos);
  const std::string ply = ReadFile(one / "points.ply");
  EXPECT_GT(ply.size(), 10000u);
  EXPECT_EQ(ply, ReadFile(out / "points.ply"));
  EXPECT_EQ(ReadFile(one / "sparse" / "images.txt"),
            ReadFile(out / "sparse" / "images.txt"));
  const testing::CommandRun status =
      testing::RunVantage("status " + (dir_ / "out.workspace").string());
  EXPECT_NE(status.output.find("cluster: 2/2 done"), std::string::npos)
      << status.output;
}

// Refused before any job is submitted, with Slurm or without.
TEST(SlurmArguments, BadInputIsRefusedBeforeSubmitting) {
  const fs::path dir = testing::MakeTempDir("slurm-args");
  const testing::CommandRun empty =
      testing::RunVantage("reconstruct " + dir.string() + " -o " +
                          (dir / "out").string() + " --slurm");
  EXPECT_EQ(empty.exit_code, 2) << empty.output;
  EXPECT_NE(empty.output.find(dir.string() + ": no images"), std::string::npos)
      << empty.output;
  EXPECT_FALSE(fs::exists(dir / "out.workspace" / "slurm"));
  const testing::CommandRun shards =
      testing::RunVantage("reconstruct " + kImages + " -o " +
                          (dir / "out").string() + " --slurm --shards 0");
  EXPECT_NE(shards.exit_code, 0);
  EXPECT_NE(shards.output.find("--shards"), std::string::npos) << shards.output;
}

TEST_F(SlurmRun, ATaskThatKeepsFailingStopsTheRunWithItsLog) {
  // Shard 1's folder is a file: that task fails on every attempt.
  const fs::path ws = dir_ / "out.workspace";
  fs::create_directories(ws / "shards");
  std::ofstream(ws / "shards" / "features-1-of-3") << "in the way";
  const testing::CommandRun run = testing::RunVantage(
      "reconstruct " + kImages + " -o " + (dir_ / "out").string() +
      " --slurm --shards 3 --retries 1");
  EXPECT_NE(run.exit_code, 0) << run.output;
  const std::string log = (ws / "logs" / "features-1.log").string();
  EXPECT_NE(run.output.find("features task 1 failed 2 times; log " + log),
            std::string::npos)
      << run.output;
  EXPECT_NE(run.output.find("not a folder"), std::string::npos) << run.output;
  EXPECT_FALSE(fs::exists(dir_ / "out"));
  const testing::CommandRun status =
      testing::RunVantage("status " + ws.string());
  EXPECT_NE(status.output.find("task 1 failed: " + log), std::string::npos)
      << status.output;
}

}  // namespace
}  // namespace vantage
