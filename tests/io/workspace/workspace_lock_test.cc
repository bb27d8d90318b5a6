// The workspace lock between real processes: a forked child holds a
// workspace while the parent tries it; the child is then killed with
// SIGKILL and its lock must be taken over.
#include "io/workspace/workspace_lock.h"

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <sstream>
#include <string>
#include <thread>

#include "io/workspace/workspace_database.h"
#include "tests/support/temp_dir_test.h"

namespace vantage {
namespace {

using WorkspaceLockTest = TempDirTest;

// Forks a child that opens `folder` as a workspace, says so through a
// pipe, then sleeps `hold_ms` (or until killed) and exits. Returns its pid
// once it holds the workspace.
pid_t ChildHoldingWorkspace(const std::string& folder, int hold_ms) {
  int ready[2];
  EXPECT_EQ(pipe(ready), 0);
  const pid_t pid = fork();
  if (pid == 0) {
    close(ready[0]);
    int status = 0;
    try {
      WorkspaceDatabase db(folder, WorkspaceDatabase::OpenMode::kCreate);
      const char byte = 1;
      if (write(ready[1], &byte, 1) != 1) status = 3;
      std::this_thread::sleep_for(std::chrono::milliseconds(hold_ms));
    } catch (...) {
      status = 4;
    }
    _exit(status);
  }
  close(ready[1]);
  char byte = 0;
  EXPECT_EQ(read(ready[0], &byte, 1), 1) << "the child never held the lock";
  close(ready[0]);
  return pid;
}

int ExitCodeOf(pid_t pid) {
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -WTERMSIG(status);
}

TEST_F(WorkspaceLockTest, SecondProcessStopsAtOnceNamingTheOwner) {
  const std::string ws = (dir_ / "ws").string();
  const pid_t child = ChildHoldingWorkspace(ws, 60000);
  const auto start = std::chrono::steady_clock::now();
  try {
    WorkspaceDatabase db(ws, WorkspaceDatabase::OpenMode::kExisting);
    ADD_FAILURE() << "opened a workspace another process holds";
  } catch (const WorkspaceInUse& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find(ws + " is in use by pid " + std::to_string(child) +
                           " (started "),
              std::string::npos)
        << message;
  }
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(5))
      << "it waited instead of stopping at once";
  kill(child, SIGKILL);
  EXPECT_EQ(ExitCodeOf(child), -SIGKILL);

  // The killed process left its lock file behind with its pid; the kernel
  // dropped the lock, so the next process takes it over.
  EXPECT_TRUE(std::filesystem::exists(dir_ / "ws" / WorkspaceLock::kFileName));
  EXPECT_NO_THROW(
      WorkspaceDatabase(ws, WorkspaceDatabase::OpenMode::kExisting));
}

TEST_F(WorkspaceLockTest, WaitingProcessGetsTheWorkspaceWhenTheOwnerEnds) {
  const std::string ws = (dir_ / "ws").string();
  const pid_t child = ChildHoldingWorkspace(ws, 700);
  std::ostringstream note;
  SetWaitForBusyWorkspaces(true, &note);
  const auto start = std::chrono::steady_clock::now();
  EXPECT_NO_THROW(
      WorkspaceDatabase(ws, WorkspaceDatabase::OpenMode::kExisting));
  const auto waited = std::chrono::steady_clock::now() - start;
  SetWaitForBusyWorkspaces(false, nullptr);
  EXPECT_EQ(ExitCodeOf(child), 0);
  EXPECT_GE(waited, std::chrono::milliseconds(300)) << "it did not wait";
  EXPECT_NE(note.str().find("in use by pid " + std::to_string(child)),
            std::string::npos)
      << note.str();
  EXPECT_NE(note.str().find("waiting"), std::string::npos) << note.str();
}

TEST_F(WorkspaceLockTest, OneProcessMayOpenItsWorkspaceManyTimes) {
  const std::string ws = (dir_ / "ws").string();
  // The stages of one run open the workspace while the run holds it.
  const auto run = WorkspaceLock::Acquire(ws);
  WorkspaceDatabase a(ws, WorkspaceDatabase::OpenMode::kCreate);
  EXPECT_NO_THROW(
      WorkspaceDatabase(ws, WorkspaceDatabase::OpenMode::kExisting));
  // And another process is still kept out while any of them is open.
  const pid_t pid = fork();
  if (pid == 0) {
    try {
      WorkspaceDatabase b(ws, WorkspaceDatabase::OpenMode::kExisting);
      _exit(0);
    } catch (const WorkspaceInUse&) {
      _exit(7);
    } catch (...) {
      _exit(8);
    }
  }
  EXPECT_EQ(ExitCodeOf(pid), 7);
}

}  // namespace
}  // namespace vantage
