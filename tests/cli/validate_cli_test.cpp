// End-to-end tests of `ripsnav validate SCENARIO`: the resolved YAML on success, one stderr line
// and exit code 2 on a bad scenario.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "cli_runner.hpp"

namespace {

namespace fs = std::filesystem;
using RunResult = ripsnav::test::CliResult;
using ripsnav::test::slurp;

class ValidateCliTest : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = ripsnav::test::scratch_dir("validate_cli"); }
  void TearDown() override { fs::remove_all(dir_); }

  std::string write(const std::string& name, const std::string& text) {
    const fs::path p = dir_ / name;
    std::ofstream(p, std::ios::binary) << text;
    return p.string();
  }

  RunResult run(const std::vector<std::string>& args) { return ripsnav::test::run_cli(dir_, args); }

  // Exit 2, nothing on stdout, exactly one stderr line equal to `line`.
  void expect_error_line(const std::vector<std::string>& args, const std::string& line) {
    const RunResult r = run(args);
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_EQ(r.out, "");
    EXPECT_EQ(r.err, line + "\n");
  }

  fs::path dir_;
};

const std::string kPresets = std::string(RIPSNAV_SOURCE_DIR) + "/maps/presets/";

TEST_F(ValidateCliTest, PrintsTheResolvedScenario) {
  const std::string path =
      write("s.yaml", "dim: 2\nmap: {builtin: thesis-sparse, seed: 4}\nrobots: {count: 20}\n");
  const RunResult r = run({"validate", path});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err, "");
  for (const char* key : {"dim: 2\n",
                          "  builtin: thesis-sparse\n",
                          "  seed: 4\n",
                          "  scale: 1\n",
                          "radius: 10\n",
                          "delta: 1.5\n",
                          "  count: 20\n",
                          "  radius: 1\n",
                          "  start: [0, 0]\n",
                          "  density: 8\n",
                          "  max_speed: 1\n",
                          "  position: [150, 250]\n",
                          "  radius: auto\n",
                          "heuristic: geodesic\n",
                          "mode: centralized\n",
                          "max_steps: 5000\n",
                          "  tail: deepest\n",
                          "  eta: 1e-06\n",
                          "  max_candidates: 64\n",
                          "events: []\n"})
    EXPECT_NE(r.out.find(key), std::string::npos) << key << "\n" << r.out;
  // The output is itself a valid scenario that resolves to the same text.
  const std::string again = write("again.yaml", r.out);
  const RunResult r2 = run({"validate", again});
  ASSERT_EQ(r2.exit_code, 0) << r2.err;
  EXPECT_EQ(r2.out.substr(r2.out.find('\n')), r.out.substr(r.out.find('\n')));
}

TEST_F(ValidateCliTest, RealMapPresetResolvesItsPath) {
  const RunResult r = run({"validate", kPresets + "den520d.yaml"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string file =
      (fs::path(RIPSNAV_SOURCE_DIR) / "tests/data/movingai/den520d.map").lexically_normal();
  EXPECT_NE(r.out.find("  file: \"" + file + "\"\n"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("  format: movingai\n"), std::string::npos) << r.out;
}

TEST_F(ValidateCliTest, BadScenarioIsOneLineAndExitTwo) {
  const std::string path =
      write("bad.yaml", "dim: 2\nmap: {builtin: thesis-dense}\nrobots: {count: 35}\ndelta: 0.5\n");
  expect_error_line({"validate", path},
                    path + ":4:8: delta: expected a number in [r, R/2) = [1, 5), got '0.5'");
  const std::string unknown = write("unknown.yaml", "dim: 2\nmapp: 1\n");
  expect_error_line({"validate", unknown},
                    unknown +
                        ":2:1: unknown key 'mapp'; expected one of: dim map radius delta robots "
                        "goal heuristic mode max_steps planner events");
}

TEST_F(ValidateCliTest, PositionsAreCheckedAgainstTheWorldUnlessNoWorld) {
  const std::string text =
      "dim: 2\nmap: {file: " + std::string(RIPSNAV_SOURCE_DIR) +
      "/tests/data/movingai/den520d.map}\nradius: 10\nrobots: {count: 3, radius: 1, start: [1.5, "
      "1.5]}\ngoal: {position: [59.5, 102.5]}\n";
  const std::string path = write("blocked.yaml", text);
  expect_error_line({"validate", path},
                    path + ":4:38: robots.start: (1.5, 1.5) is not in the free space of the map");
  const RunResult r = run({"validate", "--no-world", path});
  EXPECT_EQ(r.exit_code, 0) << r.err;
}

TEST_F(ValidateCliTest, MissingFile) {
  const std::string path = (dir_ / "nope.yaml").string();
  const RunResult r = run({"validate", path});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.out, "");
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_EQ(r.err.rfind(path + ": ", 0), 0u) << r.err;
}

}  // namespace
