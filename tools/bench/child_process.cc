#include "tools/bench/child_process.h"

#include <fcntl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cctype>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>

#include "pipeline/base/stopwatch.h"

namespace vantage::bench {
namespace {

// Opens `path` (or /dev/null) for the child, close-on-exec in this process.
int OpenForChild(const std::string& path, int flags) {
  const char* name = path.empty() ? "/dev/null" : path.c_str();
  return open(name, flags | O_CLOEXEC, 0644);
}

// In the child, between fork and exec: only async-signal-safe calls.
[[noreturn]] void ExecChild(char* const* argv, int in_fd, int out_fd,
                            int err_fd, int report_fd) {
  if (dup2(in_fd, STDIN_FILENO) < 0 || dup2(out_fd, STDOUT_FILENO) < 0 ||
      dup2(err_fd, STDERR_FILENO) < 0) {
    const int e = errno;
    (void)!write(report_fd, &e, sizeof(e));
    _exit(127);
  }
  execvp(argv[0], argv);
  const int e = errno;
  (void)!write(report_fd, &e, sizeof(e));
  _exit(127);
}

std::string DescribeStatus(int status) {
  if (WIFEXITED(status)) {
    return "exited with code " + std::to_string(WEXITSTATUS(status));
  }
  if (WIFSIGNALED(status)) {
    return std::string("killed by signal ") + strsignal(WTERMSIG(status));
  }
  return "ended with wait status " + std::to_string(status);
}

}  // namespace

ChildResult RunChild(const std::vector<std::string>& argv,
                     const std::string& stdout_path,
                     const std::string& stderr_path) {
  ChildResult result;
  if (argv.empty()) {
    result.error = "no command given";
    return result;
  }
  std::vector<char*> c_argv;
  for (const std::string& arg : argv) {
    c_argv.push_back(const_cast<char*>(arg.c_str()));
  }
  c_argv.push_back(nullptr);

  const int in_fd = OpenForChild("", O_RDONLY);
  const int out_fd = OpenForChild(stdout_path, O_WRONLY | O_CREAT | O_TRUNC);
  const int err_fd = OpenForChild(stderr_path, O_WRONLY | O_CREAT | O_TRUNC);
  int report[2] = {-1, -1};  // the child writes errno here if exec fails
  if (in_fd < 0 || out_fd < 0 || err_fd < 0 || pipe2(report, O_CLOEXEC) < 0) {
    result.error = std::string("cannot set up the child's files: ") +
                   std::strerror(errno) + " (" + stdout_path + ", " +
                   stderr_path + ")";
    for (int fd : {in_fd, out_fd, err_fd, report[0], report[1]}) {
      if (fd >= 0) close(fd);
    }
    return result;
  }

  const Stopwatch wall_time;
  const pid_t pid = fork();
  if (pid == 0) {
    ExecChild(c_argv.data(), in_fd, out_fd, err_fd, report[1]);
  }
  const int fork_errno = errno;
  for (int fd : {in_fd, out_fd, err_fd, report[1]}) close(fd);
  if (pid < 0) {
    close(report[0]);
    result.error = std::string("fork failed: ") + std::strerror(fork_errno);
    return result;
  }

  // Blocks until exec succeeds (the pipe closes) or the child reports errno.
  int exec_errno = 0;
  ssize_t got;
  do {
    got = read(report[0], &exec_errno, sizeof(exec_errno));
  } while (got < 0 && errno == EINTR);
  close(report[0]);

  int status = 0;
  rusage usage{};
  pid_t waited;
  do {
    waited = wait4(pid, &status, 0, &usage);
  } while (waited < 0 && errno == EINTR);
  result.wall_seconds = wall_time.Seconds();
  result.peak_rss_bytes = static_cast<int64_t>(usage.ru_maxrss) * 1024;
  if (waited < 0) {
    result.error = std::string("wait4 failed: ") + std::strerror(errno);
    return result;
  }
  if (got == static_cast<ssize_t>(sizeof(exec_errno))) {
    result.error = "cannot run " + argv[0] + ": " + std::strerror(exec_errno);
    return result;
  }
  result.started = true;
  if (WIFEXITED(status)) result.exit_code = WEXITSTATUS(status);
  if (WIFSIGNALED(status)) result.term_signal = WTERMSIG(status);
  if (!result.Succeeded())
    result.error = argv[0] + " " + DescribeStatus(status);
  return result;
}

std::string ReadTextFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

std::string LastLine(const std::string& text, size_t max_chars) {
  std::istringstream lines(text);
  std::string line;
  std::string last;
  while (std::getline(lines, line)) {
    if (line.find_first_not_of(" \t\r") != std::string::npos) last = line;
  }
  return last.substr(0, max_chars);
}

std::string ReasonLine(const std::string& text, size_t max_chars) {
  std::istringstream lines(text);
  std::string line;
  std::string first;
  std::string reason;
  while (std::getline(lines, line)) {
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    if (first.empty()) first = line;
    std::string lower = line;
    for (char& ch : lower) ch = static_cast<char>(std::tolower(ch));
    if (lower.find("error") != std::string::npos ||
        lower.find("check failed") != std::string::npos) {
      reason = line;
    }
  }
  return (reason.empty() ? first : reason).substr(0, max_chars);
}

}  // namespace vantage::bench
