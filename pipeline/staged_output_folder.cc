#include "pipeline/staged_output_folder.h"

#include <unistd.h>

#include <filesystem>

#include "pipeline/model/error.h"

namespace vantage {

namespace fs = std::filesystem;

StagedOutputFolder::StagedOutputFolder(std::string final_dir, bool overwrite)
    : final_(std::move(final_dir)), overwrite_(overwrite) {
  while (final_.size() > 1 && final_.back() == '/') final_.pop_back();
  std::error_code ec;
  if (fs::exists(final_, ec) && !overwrite_) {
    throw InputError(final_ +
                     ": output folder exists (use --overwrite to replace it)");
  }
  staging_ = final_ + ".partial-" + std::to_string(getpid());
  fs::remove_all(staging_, ec);
  if (!fs::create_directories(staging_, ec)) {
    throw InputError(staging_ + ": cannot create folder: " + ec.message());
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
    if (ec) throw InputError(final_ + ": cannot replace: " + ec.message());
  }
  fs::rename(staging_, final_, ec);
  if (ec) {
    if (replace) fs::rename(old, final_, ec);
    throw InputError(final_ + ": cannot create: " + ec.message());
  }
  committed_ = true;
  if (replace) fs::remove_all(old, ec);
}

}  // namespace vantage
