// One process at a time on a workspace. Two `vantage reconstruct` runs on
// one workspace would both insert the same cameras and images and one would
// die of a raw SQLite constraint error; instead the second one is told at
// once who holds the workspace, or waits for it (--wait).
//
// The lock is flock(2) on WORKSPACE/lock, a file holding the owner's pid
// and start time for the message. The kernel releases a flock when its
// process dies, however it dies, so a lock left by a killed run is taken
// over by the next one without any stale-lock guessing (the pid in the file
// is only ever read while its process still holds the lock). The file is
// never deleted: deleting it would let a third process lock a new file
// while the second still holds the old, unlinked one.
#pragma once

#include <iosfwd>
#include <memory>
#include <string>

#include "pipeline/base/error.h"

namespace vantage {

// "WORKSPACE is in use by pid N (started YYYY-MM-DD HH:MM:SS)": the user's
// to resolve (wait, or pick another -w), so an InputError (exit code 2).
class WorkspaceInUse : public InputError {
 public:
  using InputError::InputError;
};

class WorkspaceLock {
 public:
  static constexpr const char* kFileName = "lock";

  // Takes the lock of `folder` (created if missing) for this process, or
  // shares the one this process already holds (the stages of one run open
  // the workspace one after another, some of them at once). Throws
  // WorkspaceInUse when another process holds it and waiting is off, and
  // InputError (or IoError) when the lock file cannot be created.
  static std::shared_ptr<WorkspaceLock> Acquire(const std::string& folder);

  ~WorkspaceLock();
  WorkspaceLock(const WorkspaceLock&) = delete;
  WorkspaceLock& operator=(const WorkspaceLock&) = delete;

 private:
  WorkspaceLock(std::string key, int fd, int pid)
      : key_(std::move(key)), fd_(fd), pid_(pid) {}
  std::string key_;  // the folder's canonical path
  int fd_;
  int pid_;  // the process that took it
};

// Process-wide: whether Acquire waits for another process to finish with
// a workspace (printing one line to `note` first) instead of throwing
// WorkspaceInUse. Set once by the CLI's --wait; off by default, so that a
// second run never hangs silently.
void SetWaitForBusyWorkspaces(bool wait, std::ostream* note);

}  // namespace vantage
