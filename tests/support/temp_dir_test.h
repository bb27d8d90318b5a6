// A fresh folder per test (removed afterwards) as a gtest fixture, and
// whole-file helpers.
#pragma once

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>
#include <string>

#include "tests/support/temp_dir.h"

namespace vantage {

inline std::string ReadText(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

inline void WriteText(const std::filesystem::path& path,
                      const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
  ASSERT_TRUE(out.good()) << path;
}

// dir_ is a new folder named after the test, removed after it. A fixture
// that overrides SetUp() calls TempDirTest::SetUp() first.
class TempDirTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* test = ::testing::UnitTest::GetInstance()->current_test_info();
    temp_ = std::make_unique<testing::ScopedTempDir>(
        std::string(test->test_suite_name()) + "_" + test->name());
    dir_ = temp_->path();
  }
  void TearDown() override { temp_.reset(); }

  std::filesystem::path dir_;

 private:
  std::unique_ptr<testing::ScopedTempDir> temp_;
};

}  // namespace vantage
