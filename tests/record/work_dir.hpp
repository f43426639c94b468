// The per-run work directory of the record/replay tests (recordings, process logs): kept when a test failed, so
// its logs can be read, removed otherwise, so that repeated CI runs do not fill /tmp.
#pragma once

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <string>

namespace tt::test {

/// Creates `<tmp>/<prefix><pid>`.
inline std::filesystem::path make_work_dir(const std::string& prefix) {
  std::filesystem::path d = std::filesystem::temp_directory_path() / (prefix + std::to_string(::getpid()));
  std::filesystem::create_directories(d);
  return d;
}

class RemoveWorkDirOnSuccess : public ::testing::Environment {
 public:
  explicit RemoveWorkDirOnSuccess(std::filesystem::path dir) : dir_{std::move(dir)} {}
  void TearDown() override {
    if (::testing::UnitTest::GetInstance()->Passed()) {
      std::error_code ignored;
      std::filesystem::remove_all(dir_, ignored);
    }
  }

 private:
  std::filesystem::path dir_;
};

}  // namespace tt::test
