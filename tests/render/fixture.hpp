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

#include "tests/render/timed_run.hpp"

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

// A fresh per-test folder (removed at exit like the scratch copies).
inline fs::path scratch_dir() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  std::string id = std::to_string(::getpid()) + "_" + info->test_suite_name() + "_" + info->name();
  std::replace(id.begin(), id.end(), '/', '_');
  const fs::path dir = fs::temp_directory_path() / ("ripsnav_render_" + id);
  fs::remove_all(dir);
  fs::create_directories(dir);
  scratch_dirs().dirs.push_back(dir);
  return dir;
}

// The hand-built timed run folder (timed_run.hpp) in a fresh scratch folder.
inline fs::path timed_run() {
  const fs::path run = scratch_dir() / "run";
  write_timed_run(run);
  return run;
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

// Step 1 of render_fixture_2d gets a second push: a pushes.csv row (degenerate-edge frontier
// (12,9), tail 0, path 0;2, fence 2;3, viewer 3) and its two moves in paths.csv.
inline void add_second_push(const fs::path& run) {
  replace_in(run / "pushes.csv", "1,0,fence,17,7,1,3,4;5,5,1;3;5\n",
             "1,0,fence,17,7,1,3,4;5,5,1;3;5\n1,1,degenerate-edge,12,9,0,2,2;3,3,0;2\n");
  replace_in(run / "paths.csv", "1,0,2,1,8,4,10,7,0,1.5\n",
             "1,0,2,1,8,4,10,7,0,1.5\n1,1,0,2,6,7.5,8,8,0.5,1\n1,1,1,0,4,4,6,7.5,1,1.5\n");
}

}  // namespace ripsnav::render::testing
