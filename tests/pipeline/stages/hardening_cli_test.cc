// The CLI's exit codes other than 0, each for one kind of failure (README:
// Exit codes), and the workspace lock between two `vantage` processes.
// Every failure must leave nothing half-written behind.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <thread>

#include "tests/pipeline/stages/pipeline_test_util.h"

namespace vantage::testing {
namespace {

namespace fs = std::filesystem;

const std::string kSampleImages =
    std::string(VANTAGE_SOURCE_DIR) + "/datasets/sample/fountain-P11/images";

// Every file under `dir`, for "nothing half-written" checks.
std::vector<std::string> FilesUnder(const std::string& dir) {
  std::vector<std::string> files;
  if (!fs::exists(dir)) return files;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    files.push_back(e.path().lexically_relative(dir).string());
  }
  return files;
}

// Runs a shell command line, stdout and stderr together.
ChildResult RunShell(const std::string& command) {
  ChildResult result;
  FILE* pipe = popen((command + " 2>&1").c_str(), "r");
  if (pipe == nullptr) return result;
  char buffer[4096];
  while (fgets(buffer, sizeof(buffer), pipe)) result.out += buffer;
  const int status = pclose(pipe);
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return result;
}

// VANTAGE_BINARY with `args`, its files limited to `max_file_bytes`
// (RLIMIT_FSIZE): a write past it fails with EFBIG, as on a full disk.
// SIGXFSZ is ignored, as a shell's ulimit -f user would see it.
ChildResult RunVantageWithFileLimit(const std::vector<std::string>& args,
                                    rlim_t max_file_bytes,
                                    const std::string& log) {
  const pid_t pid = fork();
  if (pid == 0) {
    signal(SIGXFSZ, SIG_IGN);
    const rlimit limit{max_file_bytes, max_file_bytes};
    setrlimit(RLIMIT_FSIZE, &limit);
    std::vector<std::string> all = {VANTAGE_BINARY};
    all.insert(all.end(), args.begin(), args.end());
    std::vector<char*> argv;
    for (std::string& a : all) argv.push_back(a.data());
    argv.push_back(nullptr);
    FILE* out = std::fopen(log.c_str(), "w");
    dup2(fileno(out), STDOUT_FILENO);
    dup2(fileno(out), STDERR_FILENO);
    execv(argv[0], argv.data());
    _exit(127);
  }
  ChildResult result;
  result.exit_code = WaitChild(pid);
  result.out = ReadFile(log);
  return result;
}

// Textured pictures of nothing in common: plenty of features, no pair.
void WriteNoiseImages(const std::string& dir, int count, int width,
                      int height) {
  fs::create_directories(dir);
  for (int i = 0; i < count; ++i) {
    cv::Mat noise(height, width, CV_8UC3);
    cv::theRNG().state = 1000 + i;
    cv::randu(noise, 0, 255);
    cv::GaussianBlur(noise, noise, cv::Size(5, 5), 1.5);
    cv::imwrite(dir + "/noise" + std::to_string(i) + ".png", noise);
  }
}

TEST(ExitCodes, BadInputIsTwo) {
  TempDir dir;
  ChildResult run = RunVantage({"reconstruct", kSampleImages, "-o",
                                dir.Sub("out"), "--matcher", "nearest"});
  EXPECT_EQ(run.exit_code, 2) << run.out;
  EXPECT_TRUE(Contains(run.out, "--matcher")) << run.out;

  run = RunVantage({"ba", dir.Sub("missing.txt")});
  EXPECT_EQ(run.exit_code, 2) << run.out;
  EXPECT_TRUE(Contains(run.out, dir.Sub("missing.txt"))) << run.out;

  // A corrupt workspace file is a bad input too: the user's to replace.
  fs::create_directories(dir.Sub("ws"));
  std::string garbage(8192, 'x');
  std::FILE* f = std::fopen(dir.Sub("ws/database.db").c_str(), "wb");
  std::fwrite(garbage.data(), 1, garbage.size(), f);
  std::fclose(f);
  run = RunVantage({"match", "-w", dir.Sub("ws")});
  EXPECT_EQ(run.exit_code, 2) << run.out;
  EXPECT_TRUE(Contains(run.out, dir.Sub("ws/database.db"))) << run.out;
  EXPECT_EQ(std::count(run.out.begin(), run.out.end(), '\n'), 1) << run.out;
  EXPECT_FALSE(fs::exists(dir.Sub("out")));
}

TEST(ExitCodes, NoModelIsThree) {
  TempDir dir;
  WriteNoiseImages(dir.Sub("images"), 2, 320, 240);
  const ChildResult run = RunVantage(
      {"reconstruct", dir.Sub("images"), "-o", dir.Sub("out"), "--quiet"});
  EXPECT_EQ(run.exit_code, 3) << run.out;
  EXPECT_TRUE(Contains(run.out, "no model could be built")) << run.out;
  EXPECT_FALSE(fs::exists(dir.Sub("out")));
}

TEST(ExitCodes, AFullDiskIsFourAndLeavesNoPartialFile) {
  TempDir dir;
  fs::create_directories(dir.Sub("out"));
  // A BAL problem of ~60 kB against a 16 kB file limit.
  const ChildResult run =
      RunVantageWithFileLimit({"synth-ba", "--cameras", "10", "--points", "500",
                               "-o", dir.Sub("out/problem.txt")},
                              16 << 10, dir.Sub("log.txt"));
  EXPECT_EQ(run.exit_code, 4) << run.out;
  EXPECT_TRUE(Contains(run.out, dir.Sub("out/problem.txt"))) << run.out;
  EXPECT_TRUE(Contains(run.out, std::strerror(EFBIG))) << run.out;
  EXPECT_TRUE(FilesUnder(dir.Sub("out")).empty())
      << "left behind: " << FilesUnder(dir.Sub("out")).front();
}

TEST(ExitCodes, AFullWorkspaceIsFourNamingTheDatabase) {
  TempDir dir;
  WriteNoiseImages(dir.Sub("images"), 3, 320, 240);
  const ChildResult run = RunVantageWithFileLimit(
      {"features", dir.Sub("images"), "-w", dir.Sub("ws"), "--quiet"}, 64 << 10,
      dir.Sub("log.txt"));
  EXPECT_EQ(run.exit_code, 4) << run.out;
  EXPECT_TRUE(Contains(run.out, dir.Sub("ws/database.db") + ": cannot write: "))
      << run.out;
  EXPECT_TRUE(Contains(run.out, std::strerror(EFBIG))) << run.out;
  EXPECT_FALSE(Contains(run.out, "INSERT")) << "raw SQL shown: " << run.out;
}

// A read-only and a full file system, each a tmpfs mounted in a mount
// namespace of the command's own (root can do that; anyone else skips).
ChildResult RunOnTmpfs(const std::string& mount_point,
                       const std::string& options, const std::string& command) {
  fs::create_directories(mount_point);
  return RunShell("unshare -m --propagation private sh -c 'mount -t tmpfs -o " +
                  options + " tmpfs " + mount_point + " || exit 99; " +
                  command + "; code=$?; echo files:$(ls -A " + mount_point +
                  "); exit $code'");
}

TEST(ExitCodes, ReadOnlyOrFullOutputIsFour) {
  TempDir dir;
  const std::string synth =
      std::string(VANTAGE_BINARY) + " synth-ba --cameras 10 --points 500 -o ";
  ChildResult run =
      RunOnTmpfs(dir.Sub("ro"), "ro,size=1m", synth + dir.Sub("ro/p.txt"));
  if (run.exit_code == 99) GTEST_SKIP() << "cannot mount a tmpfs: " << run.out;
  EXPECT_EQ(run.exit_code, 4) << run.out;
  EXPECT_TRUE(Contains(run.out, dir.Sub("ro/p.txt"))) << run.out;
  EXPECT_TRUE(Contains(run.out, std::strerror(EROFS))) << run.out;

  run = RunOnTmpfs(dir.Sub("full"), "size=16k", synth + dir.Sub("full/p.txt"));
  EXPECT_EQ(run.exit_code, 4) << run.out;
  EXPECT_TRUE(Contains(run.out, std::strerror(ENOSPC))) << run.out;
  EXPECT_TRUE(Contains(run.out, "files:\n")) << "left behind: " << run.out;

  // A reconstruction whose output folder cannot be made.
  run = RunOnTmpfs(dir.Sub("ro2"), "ro,size=1m",
                   std::string(VANTAGE_BINARY) + " reconstruct " +
                       kSampleImages + " -o " + dir.Sub("ro2/out") + " -w " +
                       dir.Sub("ws") + " --quiet");
  EXPECT_EQ(run.exit_code, 4) << run.out;
  EXPECT_TRUE(Contains(run.out, dir.Sub("ro2/out"))) << run.out;
  EXPECT_TRUE(Contains(run.out, std::strerror(EROFS))) << run.out;
}

// Waits until `lock` names a pid (the owner writes it right after locking).
bool WaitForLockOwner(const std::string& lock, int pid) {
  for (int i = 0; i < 600; ++i) {
    if (Contains(ReadFile(lock), "pid " + std::to_string(pid) + "\n")) {
      return true;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return false;
}

// Starts `vantage features` on the sample into `ws` (on one thread: it
// takes seconds) and returns its pid once it holds the workspace and has
// made its tables (so that `match` finds a workspace), or -1.
int StartFeaturesHolding(const TempDir& dir, const std::string& ws) {
  const int pid =
      StartVantage({"features", kSampleImages, "-w", ws, "--threads", "1"},
                   dir.Sub("first.log"));
  if (WaitForLockOwner(ws + "/lock", pid)) {
    for (int i = 0; i < 600; ++i) {
      if (CountRows(ws + "/database.db", "images") >= 0) return pid;
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
  }
  kill(pid, SIGKILL);
  WaitChild(pid);
  return -1;
}

TEST(WorkspaceLock, SecondVantageStopsAtOnceAndAKilledOwnersLockIsTakenOver) {
  TempDir dir;
  const std::string ws = dir.Sub("ws");
  const int first = StartFeaturesHolding(dir, ws);
  ASSERT_GT(first, 0) << ReadFile(dir.Sub("first.log"));

  const auto start = std::chrono::steady_clock::now();
  ChildResult second = RunVantage({"reconstruct", kSampleImages, "-o",
                                   dir.Sub("out"), "-w", ws, "--quiet"});
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(10));
  EXPECT_EQ(second.exit_code, 2) << second.out;
  EXPECT_TRUE(Contains(second.out, ws + " is in use by pid " +
                                       std::to_string(first) + " (started "))
      << second.out;
  EXPECT_FALSE(Contains(second.out, "UNIQUE")) << second.out;
  EXPECT_FALSE(fs::exists(dir.Sub("out")));

  kill(first, SIGKILL);
  EXPECT_EQ(WaitChild(first), -1);
  // The killed run's lock file is still there, naming it; the next run
  // takes the workspace over and resumes.
  EXPECT_TRUE(Contains(ReadFile(ws + "/lock"), "pid " + std::to_string(first)));
  const ChildResult resumed = RunVantage({"match", "-w", ws, "--quiet"});
  EXPECT_EQ(resumed.exit_code, 0) << resumed.out;
}

TEST(WorkspaceLock, WaitFlagWaitsForTheOwner) {
  TempDir dir;
  const std::string ws = dir.Sub("ws");
  const int first = StartFeaturesHolding(dir, ws);
  ASSERT_GT(first, 0) << ReadFile(dir.Sub("first.log"));
  const int second =
      StartVantage({"match", "-w", ws, "--wait"}, dir.Sub("second.log"));
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  // Still waiting, and saying for whom.
  EXPECT_EQ(waitpid(second, nullptr, WNOHANG), 0)
      << ReadFile(dir.Sub("second.log"));
  EXPECT_TRUE(Contains(ReadFile(dir.Sub("second.log")),
                       "in use by pid " + std::to_string(first)))
      << ReadFile(dir.Sub("second.log"));
  kill(first, SIGKILL);
  WaitChild(first);
  EXPECT_EQ(WaitChild(second), 0) << ReadFile(dir.Sub("second.log"));
}

}  // namespace
}  // namespace vantage::testing
