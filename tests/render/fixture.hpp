// Shared helpers of the render tests: scratch copies of the fixture run folders.
#pragma once
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <string>
#include <system_error>
#include <vector>

namespace ripsnav::render::testing {

namespace fs = std::filesystem;

inline fs::path fixture_dir(const std::string& name) { return fs::path(RIPSNAV_TEST_DATA) / name; }

// Removes the scratch folders at exit (kept when a test failed, for inspection).
struct ScratchDirs {
  std::vector<fs::path> dirs;
  ~ScratchDirs() {
    if (::testing::UnitTest::GetInstance()->failed_test_count() > 0) return;
    std::error_code ec;
    for (const auto& d : dirs) fs::remove_all(d, ec);
  }
};
inline ScratchDirs& scratch_dirs() {
  static ScratchDirs d;
  return d;
}

// A fresh copy of tests/data/<name> in a per-test (and per-process) temporary folder.
inline fs::path scratch_copy(const std::string& name) {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  std::string id = std::to_string(::getpid()) + "_" + info->test_suite_name() + "_" + info->name();
  std::replace(id.begin(), id.end(), '/', '_');  // parameterised names contain '/'
  const fs::path dir = fs::temp_directory_path() / ("ripsnav_render_" + id);
  fs::remove_all(dir);
  fs::create_directories(dir);
  scratch_dirs().dirs.push_back(dir);
  fs::copy(fixture_dir(name), dir / "run", fs::copy_options::recursive);
  return dir / "run";
}

inline std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

inline void write_text(const fs::path& p, const std::string& text) {
  std::ofstream out(p, std::ios::binary);
  out << text;
}

// Replaces the first occurrence of `from` in the file.
inline void replace_in(const fs::path& p, const std::string& from, const std::string& to) {
  std::string s = slurp(p);
  const auto i = s.find(from);
  ASSERT_NE(i, std::string::npos) << from;
  s.replace(i, from.size(), to);
  write_text(p, s);
}

}  // namespace ripsnav::render::testing
