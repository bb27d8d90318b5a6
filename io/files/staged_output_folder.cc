#include "io/files/staged_output_folder.h"

#include <signal.h>
#include <unistd.h>

#include <cerrno>

#include <filesystem>

#include "pipeline/base/error.h"

namespace vantage {

namespace fs = std::filesystem;

namespace {

// A run killed before its commit leaves FINAL.partial-PID (and, killed
// mid-commit, FINAL.old-PID) behind; once PID is gone nobody will finish
// them, so the next run on FINAL removes them.
void RemoveStagingOfDeadRuns(const std::string& final_dir) {
  const fs::path final_path(final_dir);
  const fs::path parent =
      final_path.has_parent_path() ? final_path.parent_path() : fs::path(".");
  const std::string name = final_path.filename().string();
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(parent, ec)) {
    const std::string other = entry.path().filename().string();
    for (const std::string& prefix : {name + ".partial-", name + ".old-"}) {
      if (other.rfind(prefix, 0) != 0) continue;
      const std::string digits = other.substr(prefix.size());
      if (digits.empty() || digits.size() > 9 ||
          digits.find_first_not_of("0123456789") != std::string::npos) {
        continue;
      }
      const pid_t pid = static_cast<pid_t>(std::stol(digits));
      if (kill(pid, 0) != 0 && errno == ESRCH) fs::remove_all(entry.path(), ec);
    }
  }
}

}  // namespace

StagedOutputFolder::StagedOutputFolder(std::string final_dir, bool overwrite)
    : final_(std::move(final_dir)), overwrite_(overwrite) {
  while (final_.size() > 1 && final_.back() == '/') final_.pop_back();
  std::error_code ec;
  if (fs::exists(final_, ec) && !overwrite_) {
    throw InputError(final_ +
                     ": output folder exists (use --overwrite to replace it)");
  }
  RemoveStagingOfDeadRuns(final_);
  staging_ = final_ + ".partial-" + std::to_string(getpid());
  fs::remove_all(staging_, ec);
  if (!fs::create_directories(staging_, ec)) {
    throw IoError(final_ + ": cannot create the output folder (" + staging_ +
                  "): " + ec.message());
  }
}

StagedOutputFolder::~StagedOutputFolder() {
  if (committed_) return;
  std::error_code ec;
  fs::remove_all(staging_, ec);
}

void StagedOutputFolder::Commit() {
  std::error_code ec;
  const std::string old = final_ + ".old-" + std::to_string(getpid());
  const bool replace = fs::exists(final_, ec);
  if (replace) {
    fs::rename(final_, old, ec);
    if (ec) throw IoError(final_ + ": cannot replace: " + ec.message());
  }
  fs::rename(staging_, final_, ec);
  if (ec) {
    if (replace) fs::rename(old, final_, ec);
    throw IoError(final_ + ": cannot create: " + ec.message());
  }
  committed_ = true;
  if (replace) fs::remove_all(old, ec);
}

}  // namespace vantage
