// `ripsnav bench`: a tiny fig6.2 grid (results, summary, slopes, resume), bad options, the
// missing-plotter path, and one small `bench scale` mission. Grids use the euclidean heuristic and
// a few robots on thesis-free to keep the whole file well under a minute.
#include <gtest/gtest.h>

#include <algorithm>
#include <set>

#include "cli_runner.hpp"

namespace ripsnav::test {
namespace {

namespace fs = std::filesystem;

const std::string kResultsHeader =
    "map,robots,trial,seed,mode,status,steps,compute_ms_total,compute_ms_per_step,"
    "messages_per_robot_per_step,final_mean_distance,makespan_s,min_separation,min_clearance,"
    "violations";
const std::string kSummaryHeader =
    "map,robots,trials,reached,violations,steps_mean,steps_std,compute_ms_per_step_mean,"
    "compute_ms_per_step_std,messages_per_robot_per_step_mean,messages_per_robot_per_step_std";

struct Csv {
  std::string header;
  std::vector<std::vector<std::string>> rows;
};

std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> out(1);
  for (const char c : s) {
    if (c == ',')
      out.emplace_back();
    else
      out.back() += c;
  }
  return out;
}

Csv read_csv(const fs::path& p) {
  Csv c;
  std::istringstream in(slurp(p));
  std::string line;
  std::getline(in, c.header);
  while (std::getline(in, line))
    if (!line.empty()) c.rows.push_back(split(line));
  return c;
}

// The folders (not files) directly inside dir.
std::set<std::string> folders(const fs::path& dir) {
  std::set<std::string> out;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.is_directory()) out.insert(e.path().filename().string());
  return out;
}

int line_count(const std::string& s) {
  return static_cast<int>(std::count(s.begin(), s.end(), '\n'));
}

class BenchCli : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = scratch_dir("bench_cli"); }
  void TearDown() override {
    if (!HasFailure()) fs::remove_all(dir_);
  }
  CliResult fig(const fs::path& out, const std::string& robots, const std::string& trials,
                std::vector<std::string> extra = {}, const std::vector<std::string>& env = {}) {
    std::vector<std::string> args{"bench",       "fig6.2",    "--maps",   "thesis-free",
                                  "--robots",    robots,      "--trials", trials,
                                  "--max-steps", "300",       "--jobs",   "2",
                                  "--heuristic", "euclidean", "--out",    out.string()};
    args.insert(args.end(), extra.begin(), extra.end());
    return run_cli(dir_, args, env);
  }
  fs::path dir_;
};

TEST_F(BenchCli, Fig62TinyGridThenResumeRunsNothingNew) {
  const fs::path out = dir_ / "fig";
  const CliResult r = fig(out, "6,8", "2");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(r.out.ends_with(out.string() + "\n")) << r.out;        // the last line is the folder
  EXPECT_NE(r.out.find("thesis-free"), std::string::npos) << r.out;  // the slope table

  const Csv results = read_csv(out / "results.csv");
  EXPECT_EQ(results.header, kResultsHeader);
  ASSERT_EQ(results.rows.size(), 4u);
  const std::set<std::string> statuses{"reached", "rendezvous", "stalled", "max_steps",
                                       "violation"};
  std::set<std::string> missions;
  for (const auto& row : results.rows) {
    ASSERT_EQ(row.size(), 15u);
    EXPECT_EQ(row[0], "thesis-free");
    EXPECT_EQ(row[3], row[2]);  // robots.seed = trial
    EXPECT_EQ(row[4], "centralized");
    EXPECT_TRUE(statuses.count(row[5])) << row[5];
    EXPECT_GT(std::stoi(row[6]), 0);
    EXPECT_EQ(row[9], "");  // centralized: no messages
    EXPECT_EQ(row[14], "0");
    missions.insert(row[1] + "-" + row[2]);
  }
  EXPECT_EQ(missions, (std::set<std::string>{"6-1", "6-2", "8-1", "8-2"}));

  const Csv summary = read_csv(out / "summary.csv");
  EXPECT_EQ(summary.header, kSummaryHeader);
  ASSERT_EQ(summary.rows.size(), 2u);
  EXPECT_EQ(summary.rows[0][1], "6");  // map order, then N
  EXPECT_EQ(summary.rows[1][1], "8");
  for (const auto& row : summary.rows) {
    EXPECT_EQ(row[2], "2");
    EXPECT_GT(std::stod(row[7]), 0.0);  // compute_ms_per_step_mean
    EXPECT_EQ(row[9], "");
  }
  const Csv slopes = read_csv(out / "slopes.csv");
  EXPECT_EQ(slopes.header, "map,quantity,slope");
  EXPECT_EQ(slopes.rows.size(), 2u);
  // The figure needs Debian's python3-matplotlib; without it there is a note instead.
  EXPECT_TRUE(fs::exists(out / "fig6_2.png") || r.err.find("note:") != std::string::npos) << r.err;

  const std::string summary_text = slurp(out / "summary.csv");
  // Resume: with the run folders gone, nothing may be run again (no folder reappears).
  for (const auto& name : folders(out / "runs")) fs::remove_all(out / "runs" / name);
  const CliResult again = fig(out, "6,8", "2", {"--resume"});
  ASSERT_EQ(again.exit_code, 0) << again.err;
  EXPECT_TRUE(folders(out / "runs").empty());
  EXPECT_EQ(read_csv(out / "results.csv").rows.size(), 4u);
  EXPECT_EQ(slurp(out / "summary.csv"), summary_text);

  // Resume with one more trial of N = 6 runs exactly that mission.
  const CliResult more = fig(out, "6", "3", {"--resume"});
  ASSERT_EQ(more.exit_code, 0) << more.err;
  EXPECT_EQ(folders(out / "runs"), (std::set<std::string>{"thesis-free-6-3"}));
  EXPECT_EQ(read_csv(out / "results.csv").rows.size(), 5u);
  const Csv summary3 = read_csv(out / "summary.csv");
  ASSERT_EQ(summary3.rows.size(), 1u);
  EXPECT_EQ(summary3.rows[0][2], "3");
}

TEST_F(BenchCli, BadInputsExitTwoWithOneLine) {
  const std::vector<std::vector<std::string>> cases{
      {"--robots", "0"},          {"--robots", "abc"},  {"--robots", "5,5"},
      {"--trials", "0"},          {"--maps", "nosuch"}, {"--mode", "decentralized"},
      {"--heuristic", "optimal"}, {"--jobs", "0"},
  };
  for (const auto& c : cases) {
    const fs::path out = dir_ / "bad";
    std::vector<std::string> args{"bench", "fig6.2", "--out", out.string()};
    args.insert(args.end(), c.begin(), c.end());
    const CliResult r = run_cli(dir_, args);
    EXPECT_EQ(r.exit_code, 2) << c[0] << " " << c[1] << ": " << r.err;
    EXPECT_EQ(line_count(r.err), 1) << r.err;
    EXPECT_EQ(r.out, "");
    EXPECT_FALSE(fs::exists(out)) << c[0];  // options are checked before anything is written
    if (c[1] == "decentralized") {
      EXPECT_EQ(r.err, "--mode: decentralized is not implemented yet; use centralized\n");
    }
  }
  const CliResult scale = run_cli(dir_, {"bench", "scale", "--mode", "decentralized"});
  EXPECT_EQ(scale.exit_code, 2);
  EXPECT_EQ(scale.err, "--mode: decentralized is not implemented yet; use centralized\n");
  const CliResult none = run_cli(dir_, {"bench"});
  EXPECT_EQ(none.exit_code, 2);
  EXPECT_EQ(line_count(none.err), 1) << none.err;
}

TEST_F(BenchCli, MissingPythonIsANoteAndTheCsvsAreWritten) {
  const fs::path out = dir_ / "nopy";
  const CliResult r = fig(out, "4", "1", {}, {"RIPSNAV_PYTHON=" + (dir_ / "no-python").string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(line_count(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("not drawn"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out / "fig6_2.png"));
  EXPECT_EQ(read_csv(out / "results.csv").rows.size(), 1u);
  EXPECT_EQ(read_csv(out / "summary.csv").rows.size(), 1u);
}

TEST_F(BenchCli, ScaleWritesOneRowOfPositiveNumbers) {
  const fs::path out = dir_ / "scale";
  const CliResult r =
      run_cli(dir_, {"bench", "scale", "--robots", "200", "--steps", "5", "--out", out.string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(r.out.ends_with(out.string() + "\n")) << r.out;
  const Csv csv = read_csv(out / "scale.csv");
  EXPECT_EQ(csv.header,
            "robots,dim,mode,steps,step_ms_median,step_ms_p90,peak_rss_mb,"
            "messages_per_robot_per_step");
  ASSERT_EQ(csv.rows.size(), 1u);
  const auto& row = csv.rows[0];
  ASSERT_EQ(row.size(), 8u);
  EXPECT_EQ(row[0], "200");
  EXPECT_EQ(row[1], "2");
  EXPECT_EQ(row[2], "centralized");
  EXPECT_GT(std::stoi(row[3]), 0);
  EXPECT_LE(std::stoi(row[3]), 5);
  const double median = std::stod(row[4]), p90 = std::stod(row[5]), rss = std::stod(row[6]);
  EXPECT_GT(median, 0.0);
  EXPECT_GE(p90, median);
  EXPECT_GT(rss, 0.0);
  EXPECT_EQ(row[7], "");
}

}  // namespace
}  // namespace ripsnav::test
