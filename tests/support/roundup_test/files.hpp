// Files for the test programs: a temporary folder of the running test, whole
// files read and written, occurrences counted, the shipped scenarios.
#pragma once

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#ifndef ROUNDUP_SCENARIO_DIR
#error "ROUNDUP_SCENARIO_DIR must be defined (tests/support/support.cmake)"
#endif

namespace roundup::test {

namespace fs = std::filesystem;

/// deploy/scenarios/`name` (e.g. "smoke.yaml").
inline std::string scenario_file(const std::string& name) { return std::string(ROUNDUP_SCENARIO_DIR) + "/" + name; }

/// The whole file at `p` ("" if it cannot be read).
inline std::string slurp(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}

/// Writes `text` to the file at `p`.
inline void write_file(const fs::path& p, const std::string& text) {
  std::ofstream out(p, std::ios::binary);
  out << text;
}

/// How many times `what` occurs in `text` (overlapping occurrences count).
inline long count_of(const std::string& text, const std::string& what) {
  long n = 0;
  for (auto pos = text.find(what); pos != std::string::npos; pos = text.find(what, pos + 1)) ++n;
  return n;
}

/// A fresh folder of the running test under the system temp dir
/// (roundup-PREFIX-TEST-TAG-PID), removed at the end unless the test failed
/// (kept for a look).
class TempDir {
 public:
  explicit TempDir(const std::string& tag, const std::string& prefix = "component") {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    path_ = fs::temp_directory_path() /
            ("roundup-" + prefix + "-" + std::string(info->name()) + "-" + tag + "-" + std::to_string(getpid()));
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    if (!::testing::Test::HasFailure()) fs::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

}  // namespace roundup::test
