#include "io/workspace/workspace_lock.h"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <map>
#include <mutex>
#include <ostream>

namespace vantage {
namespace {

struct Registry {
  std::mutex mutex;
  // This process's locks by canonical folder; weak, so that the last
  // WorkspaceDatabase closed releases the lock.
  std::map<std::string, std::weak_ptr<WorkspaceLock>> held;
  bool wait = false;
  std::ostream* note = nullptr;
};

Registry& TheRegistry() {
  static Registry* registry = new Registry;  // never destroyed: used at exit
  return *registry;
}

std::string Now() {
  const std::time_t now = std::time(nullptr);
  std::tm local{};
  localtime_r(&now, &local);
  char text[32];
  std::strftime(text, sizeof(text), "%Y-%m-%d %H:%M:%S", &local);
  return text;
}

std::string ReadAll(int fd) {
  std::string text;
  char buffer[256];
  off_t offset = 0;
  for (;;) {
    const ssize_t n = pread(fd, buffer, sizeof(buffer), offset);
    if (n <= 0) break;
    text.append(buffer, static_cast<size_t>(n));
    offset += n;
  }
  return text;
}

// "pid N (started T)" from the owner's file, or a plainer phrase when it
// has not written it yet (it locks first, then writes).
std::string DescribeOwner(int fd) {
  const std::string text = ReadAll(fd);
  long pid = 0;
  char started[32] = {0};
  if (std::sscanf(text.c_str(), "pid %ld\nstarted %31[^\n]", &pid, started) ==
          2 &&
      pid > 0) {
    return "pid " + std::to_string(pid) + " (started " + started + ")";
  }
  return "another process";
}

[[noreturn]] void FailOn(const std::string& path, const char* what) {
  throw IoError(path + ": cannot " + what +
                " the workspace lock: " + std::strerror(errno));
}

}  // namespace

void SetWaitForBusyWorkspaces(bool wait, std::ostream* note) {
  Registry& registry = TheRegistry();
  std::lock_guard<std::mutex> guard(registry.mutex);
  registry.wait = wait;
  registry.note = note;
}

std::shared_ptr<WorkspaceLock> WorkspaceLock::Acquire(
    const std::string& folder) {
  std::error_code error;
  if (!std::filesystem::create_directories(folder, error) && error) {
    throw IoError(folder +
                  ": cannot create the workspace folder: " + error.message());
  }
  // Canonical only once the folder exists (weakly_canonical leaves a
  // missing relative path relative, so the same folder would get two keys).
  const std::string key = std::filesystem::canonical(folder, error).string();
  Registry& registry = TheRegistry();
  std::lock_guard<std::mutex> guard(registry.mutex);
  // A forked child inherits the registry but is another process: it must
  // take its own lock (and so finds its parent holding it).
  if (auto held = registry.held[key].lock(); held && held->pid_ == getpid()) {
    return held;
  }

  const std::string path = (std::filesystem::path(folder) / kFileName).string();
  const int fd = open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd < 0) FailOn(path, "create");
  if (flock(fd, LOCK_EX | LOCK_NB) != 0) {
    if (errno != EWOULDBLOCK) {
      close(fd);
      FailOn(path, "take");
    }
    const std::string message = folder + " is in use by " + DescribeOwner(fd);
    if (!registry.wait) {
      close(fd);
      throw WorkspaceInUse(message +
                           "; wait for it to finish (--wait) or use another "
                           "workspace (-w)");
    }
    if (registry.note != nullptr) {
      *registry.note << "vantage: " << message << "; waiting for it\n"
                     << std::flush;
    }
    while (flock(fd, LOCK_EX) != 0) {
      if (errno != EINTR) {
        close(fd);
        FailOn(path, "take");
      }
    }
  }
  const std::string owner =
      "pid " + std::to_string(getpid()) + "\nstarted " + Now() + "\n";
  if (ftruncate(fd, 0) != 0 || pwrite(fd, owner.data(), owner.size(), 0) !=
                                   static_cast<ssize_t>(owner.size())) {
    const int saved = errno;
    close(fd);
    errno = saved;
    FailOn(path, "write");
  }
  std::shared_ptr<WorkspaceLock> lock(new WorkspaceLock(key, fd, getpid()));
  registry.held[key] = lock;
  return lock;
}

WorkspaceLock::~WorkspaceLock() {
  // Closing the last descriptor releases the flock. The file keeps the
  // last owner's pid, which is only read while someone holds the lock.
  close(fd_);
}

}  // namespace vantage
