// Temporary folders for tests and fuzz harnesses, in one place:
//  - MakeTempDir(name): a new, empty folder of a unique name (mkdtemp), left
//    in place (tests that keep a run's output for a person to look at);
//  - ScopedTempDir: the same, removed with everything in it when the object
//    goes out of scope.
// Both live under `base` (the system's temporary folder, $TMPDIR, unless
// given), so parallel ctest processes and repeated runs never share one.
#pragma once

#include <cstdlib>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <system_error>

namespace vantage::testing {

inline std::filesystem::path MakeTempDir(const std::string& name,
                                         std::filesystem::path base = {}) {
  if (base.empty()) base = std::filesystem::temp_directory_path();
  std::string pattern = (base / ("vantage_" + name + "_XXXXXX")).string();
  if (mkdtemp(pattern.data()) == nullptr) {
    throw std::runtime_error("cannot make a temporary folder " + pattern);
  }
  return pattern;
}

class ScopedTempDir {
 public:
  explicit ScopedTempDir(const std::string& name = "test",
                         const std::filesystem::path& base = {})
      : path_(MakeTempDir(name, base)) {}
  ~ScopedTempDir() {
    std::error_code ignored;  // a test's leftovers must not fail it
    std::filesystem::remove_all(path_, ignored);
  }
  ScopedTempDir(const ScopedTempDir&) = delete;
  ScopedTempDir& operator=(const ScopedTempDir&) = delete;

  const std::filesystem::path& path() const { return path_; }
  // A path inside the folder, as a string.
  std::string Sub(const std::string& name) const {
    return (path_ / name).string();
  }

 private:
  std::filesystem::path path_;
};

}  // namespace vantage::testing
