// An output folder that appears complete or not at all: everything is
// written into a sibling staging folder, which Commit() renames into place.
// A failed or interrupted run leaves no partial output folder behind.
#pragma once

#include <string>

namespace vantage {

class StagedOutputFolder {
 public:
  // Throws InputError if `final_dir` exists and `overwrite` is false, or
  // if the staging folder cannot be made.
  StagedOutputFolder(std::string final_dir, bool overwrite);
  ~StagedOutputFolder();  // removes the staging folder unless committed
  StagedOutputFolder(const StagedOutputFolder&) = delete;
  StagedOutputFolder& operator=(const StagedOutputFolder&) = delete;

  const std::string& path() const { return staging_; }  // write here
  const std::string& final_path() const { return final_; }
  void Commit();  // replaces an existing final folder when overwriting

 private:
  std::string final_;
  std::string staging_;
  bool overwrite_;
  bool committed_ = false;
};

}  // namespace vantage
