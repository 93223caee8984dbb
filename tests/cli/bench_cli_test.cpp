// `ripsnav bench`: a tiny fig6.2 grid (results, summary, slopes, resume) in both modes, bad
// options, the missing-plotter path, small `bench scale` missions in both modes, `bench fig6.1`
// (the thesis mission itself: it takes a few seconds) with its evenly spaced fallback, and a
// six-mission `bench stress` drawing both modes and a failure.
// Grids use the euclidean heuristic and a few robots on thesis-free to keep the whole file well
// under a minute.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "cli_runner.hpp"

namespace ripsnav::test {
namespace {

namespace fs = std::filesystem;

const std::string kResultsHeader =
    "map,robots,trial,seed,mode,status,steps,compute_ms_total,compute_ms_per_step,"
    "messages_per_robot_per_step,final_mean_distance,makespan_s,min_separation,min_clearance,"
    "violations,makespan_ratio,pushes_per_step";
const std::string kSummaryHeader =
    "map,robots,trials,reached,violations,steps_mean,steps_std,compute_ms_per_step_mean,"
    "compute_ms_per_step_std,messages_per_robot_per_step_mean,messages_per_robot_per_step_std,"
    "makespan_ratio_mean,makespan_ratio_std,pushes_per_step_mean,pushes_per_step_std";

// bench's number format (%.9g).
std::string fmt9(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  return buf;
}

// "mean" and "sample std" columns as bench writes them, over the values ascending; "" for none.
std::pair<std::string, std::string> mean_std(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  if (v.empty()) return {"", ""};
  double sum = 0;
  for (const double x : v) sum += x;
  const double m = sum / static_cast<double>(v.size());
  if (v.size() < 2) return {fmt9(m), ""};
  double sq = 0;
  for (const double x : v) sq += (x - m) * (x - m);
  return {fmt9(m), fmt9(std::sqrt(sq / static_cast<double>(v.size() - 1)))};
}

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

// The number after "WORD " in summary.json's network text ("latency L loss P dup P"), or -1.
double network_value(const std::string& summary, const std::string& word) {
  const auto net = summary.find("\"network\"");
  const auto at = net == std::string::npos ? net : summary.find(" " + word + " ", net);
  return at == std::string::npos ? -1.0 : std::stod(summary.substr(at + word.size() + 2));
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
  std::map<std::string, std::vector<double>> ratios, pushes;  // by robot count
  for (const auto& row : results.rows) {
    ASSERT_EQ(row.size(), 17u);
    EXPECT_EQ(row[0], "thesis-free");
    EXPECT_EQ(row[3], row[2]);  // robots.seed = trial
    EXPECT_EQ(row[4], "centralized");
    EXPECT_TRUE(statuses.count(row[5])) << row[5];
    EXPECT_GT(std::stoi(row[6]), 0);
    EXPECT_EQ(row[9], "");  // centralized: no messages
    EXPECT_EQ(row[14], "0");
    missions.insert(row[1] + "-" + row[2]);
    // Makespan, its ratio to the lower bound and the pushes per step come from summary.json.
    const auto sj = nlohmann::json::parse(slurp(
        out / "runs" / ("thesis-free-" + row[1] + "-" + row[2] + "-centralized") / "summary.json"));
    // Copied as written (17 digits), so they read back exactly.
    EXPECT_EQ(std::stod(row[11]), sj["makespan_s"].get<double>());
    ASSERT_TRUE(sj["makespan_ratio"].is_number()) << sj.dump();  // no events: a bound exists
    EXPECT_EQ(std::stod(row[15]), sj["makespan_ratio"].get<double>());
    EXPECT_GE(std::stod(row[15]), 1.0);  // no mission beats its lower bound
    EXPECT_EQ(row[16], fmt9(sj["pushes_total"].get<double>() / sj["steps"].get<double>()));
    if (row[5] == "reached") ratios[row[1]].push_back(std::stod(row[15]));
    pushes[row[1]].push_back(std::stod(row[16]));
  }
  EXPECT_EQ(missions, (std::set<std::string>{"6-1", "6-2", "8-1", "8-2"}));

  const Csv summary = read_csv(out / "summary.csv");
  EXPECT_EQ(summary.header, kSummaryHeader);
  ASSERT_EQ(summary.rows.size(), 2u);
  EXPECT_EQ(summary.rows[0][1], "6");  // map order, then N
  EXPECT_EQ(summary.rows[1][1], "8");
  for (const auto& row : summary.rows) {
    ASSERT_EQ(row.size(), 15u);
    EXPECT_EQ(row[2], "2");
    EXPECT_GT(std::stod(row[7]), 0.0);  // compute_ms_per_step_mean
    EXPECT_EQ(row[9], "");
    // Makespan ratio over the missions that reached the goal, pushes per step over all.
    const auto [ratio_mean, ratio_std] = mean_std(ratios[row[1]]);
    EXPECT_EQ(row[11], ratio_mean) << row[1];
    EXPECT_EQ(row[12], ratio_std) << row[1];
    const auto [push_mean, push_std] = mean_std(pushes[row[1]]);
    EXPECT_EQ(row[13], push_mean) << row[1];
    EXPECT_EQ(row[14], push_std) << row[1];
    EXPECT_NE(row[13], "");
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
  EXPECT_EQ(folders(out / "runs"), (std::set<std::string>{"thesis-free-6-3-centralized"}));
  EXPECT_EQ(read_csv(out / "results.csv").rows.size(), 5u);
  const Csv summary3 = read_csv(out / "summary.csv");
  ASSERT_EQ(summary3.rows.size(), 1u);
  EXPECT_EQ(summary3.rows[0][2], "3");
}

// A decentralized grid fills the messages columns; resuming the same folder in centralized mode
// runs the centralized mission (rows are keyed by mode) and its summary has no messages.
TEST_F(BenchCli, Fig62DecentralizedFillsMessagesAndResumeKeepsModesApart) {
  const fs::path out = dir_ / "dec";
  const CliResult r = fig(out, "2,3", "1", {"--mode", "decentralized", "--loss", "0.1"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("messages_per_robot_per_step"), std::string::npos) << r.out;
  const Csv results = read_csv(out / "results.csv");
  ASSERT_EQ(results.rows.size(), 2u);
  for (const auto& row : results.rows) {
    ASSERT_EQ(row.size(), 17u);
    EXPECT_EQ(row[4], "decentralized");
    EXPECT_GT(std::stod(row[9]), 0.0) << row[9];  // numeric, and robots do talk
    EXPECT_EQ(row[14], "0");
    const fs::path run = out / "runs" / ("thesis-free-" + row[1] + "-1-decentralized");
    EXPECT_NE(slurp(run.string() + ".yaml").find("mode: decentralized"), std::string::npos);
    // --loss reached the mission.
    const std::string sj = slurp(run / "summary.json");
    EXPECT_EQ(network_value(sj, "loss"), 0.1) << sj;
    EXPECT_EQ(network_value(sj, "dup"), 0.0) << sj;
  }
  const Csv summary = read_csv(out / "summary.csv");
  ASSERT_EQ(summary.rows.size(), 2u);
  for (const auto& row : summary.rows) {
    EXPECT_GT(std::stod(row[9]), 0.0) << row[9];  // mean; one trial: no std
    EXPECT_EQ(row[10], "");
  }
  const Csv slopes = read_csv(out / "slopes.csv");
  ASSERT_EQ(slopes.rows.size(), 3u);
  EXPECT_EQ(slopes.rows[2][1], "messages_per_robot_per_step");
  EXPECT_NO_THROW((void)std::stod(slopes.rows[2][2])) << slopes.rows[2][2];

  const CliResult c = fig(out, "2", "1", {"--resume"});
  ASSERT_EQ(c.exit_code, 0) << c.err;
  EXPECT_TRUE(folders(out / "runs").count("thesis-free-2-1-centralized"));
  const Csv both = read_csv(out / "results.csv");
  ASSERT_EQ(both.rows.size(), 3u);
  EXPECT_EQ(both.rows[2][4], "centralized");
  EXPECT_EQ(both.rows[2][9], "");
  const Csv csum = read_csv(out / "summary.csv");
  ASSERT_EQ(csum.rows.size(), 1u);
  EXPECT_EQ(csum.rows[0][2], "1");  // the decentralized row of N = 2 is not counted
  EXPECT_EQ(csum.rows[0][9], "");
}

TEST_F(BenchCli, BadInputsExitTwoWithOneLine) {
  const std::vector<std::vector<std::string>> cases{
      {"--robots", "0"},          {"--robots", "abc"},  {"--robots", "5,5"},
      {"--trials", "0"},          {"--maps", "nosuch"}, {"--mode", "dec"},
      {"--heuristic", "optimal"}, {"--jobs", "0"},
      {"--mode", "centralized,decentralized"},  // one mode per grid
      {"--mode", "both"},
      {"--loss", "0.1"},  // network flags need --mode decentralized
      {"--latency", "const:1"},
      {"--consensus", "flood"},
      {"--consensus", "gossip"},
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
    if (c[0] == "--loss") {
      EXPECT_EQ(r.err,
                "--loss: only with --mode decentralized (centralized missions send no messages)\n");
    }
  }
  const std::vector<std::vector<std::string>> dec_cases{
      {"--loss", "1.5"}, {"--dup", "-0.1"}, {"--latency", "gauss:1"}};
  for (const auto& c : dec_cases) {
    const fs::path out = dir_ / "bad";
    const CliResult r = run_cli(dir_, {"bench", "fig6.2", "--mode", "decentralized", "--out",
                                       out.string(), c[0], c[1]});
    EXPECT_EQ(r.exit_code, 2) << c[0] << " " << c[1] << ": " << r.err;
    EXPECT_EQ(line_count(r.err), 1) << r.err;
    EXPECT_TRUE(r.err.starts_with(c[0] + ":")) << r.err;
    EXPECT_FALSE(fs::exists(out)) << c[0];
  }
  for (const std::string mode : {"dec", "centralized,", "centralized,centralized"}) {
    const CliResult scale = run_cli(dir_, {"bench", "scale", "--mode", mode});
    EXPECT_EQ(scale.exit_code, 2) << mode;
    EXPECT_EQ(line_count(scale.err), 1) << scale.err;
    EXPECT_TRUE(scale.err.starts_with("--mode: ")) << scale.err;
  }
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
            "messages_per_robot_per_step,pushes_per_step,push_ms_median,certify_ms_median");
  ASSERT_EQ(csv.rows.size(), 1u);
  const auto& row = csv.rows[0];
  ASSERT_EQ(row.size(), 11u);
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
  EXPECT_GT(std::stod(row[8]), 1.0);  // pushes: auto at 200 robots pushes several chains
  EXPECT_GT(std::stod(row[9]), 0.0);
  EXPECT_LT(std::stod(row[9]), median);
  EXPECT_EQ(row[10], "");  // not certified
}

// --pushes 1 pins one push per step; --certify adds the certificate's median; a bad --pushes is
// one clear line and exit code 2.
TEST_F(BenchCli, ScalePushesAndCertify) {
  const fs::path out = dir_ / "scale1";
  const CliResult r = run_cli(dir_, {"bench", "scale", "--robots", "200", "--steps", "4",
                                     "--pushes", "1", "--certify", "--out", out.string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const Csv csv = read_csv(out / "scale.csv");
  ASSERT_EQ(csv.rows.size(), 1u);
  const auto& row = csv.rows[0];
  EXPECT_EQ(row[8], "1");
  EXPECT_EQ(row[9], row[4]);  // one push: the step is the push
  EXPECT_GT(std::stod(row[10]), 0.0);
  EXPECT_NE(slurp(out / "runs" / "2d-200-centralized.yaml").find("planner: {pushes: 1}"),
            std::string::npos);
  const CliResult bad =
      run_cli(dir_, {"bench", "scale", "--pushes", "0", "--out", (dir_ / "bad").string()});
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_EQ(line_count(bad.err), 1) << bad.err;
  EXPECT_NE(bad.err.find("--pushes"), std::string::npos) << bad.err;
}

TEST_F(BenchCli, ScaleBothModesWritesOneRowEachWithMessagesForDecentralized) {
  const fs::path out = dir_ / "scale2";
  const CliResult r = run_cli(dir_, {"bench", "scale", "--robots", "30", "--steps", "5", "--mode",
                                     "centralized,decentralized", "--out", out.string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("N = 30: step_ms_median decentralized/centralized "), std::string::npos)
      << r.out;
  const Csv csv = read_csv(out / "scale.csv");
  ASSERT_EQ(csv.rows.size(), 2u);
  EXPECT_EQ(csv.rows[0][2], "centralized");
  EXPECT_EQ(csv.rows[0][7], "");
  EXPECT_EQ(csv.rows[1][2], "decentralized");
  EXPECT_EQ(csv.rows[1][0], "30");
  EXPECT_GT(std::stod(csv.rows[1][4]), 0.0);
  EXPECT_GT(std::stod(csv.rows[1][7]), 0.0) << csv.rows[1][7];
  EXPECT_TRUE(fs::exists(out / "runs" / "2d-30-decentralized" / "steps.csv"));
}

// Width and height from a PNG's IHDR chunk; {0, 0} unless the file starts with the PNG magic.
std::pair<int, int> png_size(const fs::path& p) {
  const std::string b = slurp(p);
  if (b.size() < 24 || b.compare(0, 8, "\x89PNG\r\n\x1a\n") != 0) return {0, 0};
  auto be32 = [&](std::size_t at) {
    int v = 0;
    for (std::size_t i = 0; i < 4; ++i) v = v * 256 + static_cast<unsigned char>(b[at + i]);
    return v;
  };
  return {be32(16), be32(20)};
}

TEST_F(BenchCli, Fig61PicksEightAscendingStepsAndWritesTheMontage) {
  const fs::path out = dir_ / "fig61";
  const CliResult r = run_cli(dir_, {"bench", "fig6.1", "--out", out.string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(r.out.ends_with(out.string() + "\n")) << r.out;
  const Csv steps = read_csv(out / "fig6_1_steps.csv");
  EXPECT_EQ(steps.header, "panel,phase,step");
  ASSERT_EQ(steps.rows.size(), 8u);
  const int last = std::stoi(read_csv(out / "run" / "steps.csv").rows.back()[0]);
  std::vector<std::string> phases;
  int prev = -1;
  for (std::size_t i = 0; i < 8; ++i) {
    const auto& row = steps.rows[i];
    ASSERT_EQ(row.size(), 3u);
    EXPECT_EQ(row[0], std::to_string(i + 1));
    const int step = std::stoi(row[2]);
    EXPECT_GT(step, prev) << "panel " << row[0];
    prev = step;
    phases.push_back(row[1]);
    EXPECT_NE(r.out.find(row[1]), std::string::npos) << r.out;  // printed with its phase
    EXPECT_TRUE(fs::exists(out / "panels" / ("panel_" + row[0] + "_step_" + row[2] + ".png")));
  }
  EXPECT_EQ(std::stoi(steps.rows[0][2]), 0);
  EXPECT_EQ(std::stoi(steps.rows[7][2]), last);  // the final step
  // The thesis-dense mission goes through narrow passages on degenerate frontiers.
  EXPECT_EQ(r.err, "");
  EXPECT_EQ(phases, (std::vector<std::string>{"band forms", "band forms", "deforms",
                                              "gathers at corridor", "passes corridor", "re-forms",
                                              "deforms", "gathers at goal"}));
  // The gathering panel is the frame before the first corridor_entered row.
  const std::string events = slurp(out / "run" / "events.jsonl");
  const std::string entered = "\"corridor_entered\",\"step\":";
  const auto at = events.find(entered);
  ASSERT_NE(at, std::string::npos);
  EXPECT_EQ(std::stoi(events.substr(at + entered.size())) - 1, std::stoi(steps.rows[3][2]));
  const auto [w, h] = png_size(out / "fig6_1.png");
  EXPECT_EQ(w, 4 * 480 + 5 * 8);  // 2 x 4 panels of the default 480x640, 8 px apart
  EXPECT_EQ(h, 2 * (30 + 640) + 3 * 8);

  // Every push of a step counts: the passing row d made degenerate in a second push only is
  // still the passing row; with push 0 alone turned into a fence another row is picked.
  const int d = std::stoi(steps.rows[4][2]) + 1;
  const std::string run_steps = slurp(out / "run" / "steps.csv");
  const std::string row_start = "\n" + std::to_string(d) + ",";
  const auto at_row = run_steps.find(row_start);
  ASSERT_NE(at_row, std::string::npos);
  const auto kind_at = at_row + row_start.size();
  const std::string kind = run_steps.substr(kind_at, run_steps.find(',', kind_at) - kind_at);
  ASSERT_TRUE(kind.starts_with("degenerate")) << kind;
  const std::string pushes = slurp(out / "run" / "pushes.csv");
  const std::string push0 = row_start + "0," + kind + ",";
  const auto at_push = pushes.find(push0);
  ASSERT_NE(at_push, std::string::npos);
  const auto rest_at = at_push + push0.size();
  const std::string rest = pushes.substr(rest_at, pushes.find('\n', rest_at) + 1 - rest_at);
  auto fig_of = [&](const std::string& name, bool second_push) {
    const fs::path run = dir_ / name;
    fs::copy(out / "run", run, fs::copy_options::recursive);
    std::string st = run_steps, pu = pushes;
    st.replace(kind_at, kind.size(), "fence");
    pu.replace(at_push, push0.size() + rest.size(),
               row_start + "0,fence," + rest +
                   (second_push ? std::to_string(d) + ",1," + kind + "," + rest : ""));
    std::ofstream(run / "steps.csv", std::ios::binary) << st;
    std::ofstream(run / "pushes.csv", std::ios::binary) << pu;
    const CliResult f = run_cli(dir_, {"bench", "fig6.1", "--run", run.string(), "--size",
                                       "64x80", "--out", (dir_ / (name + "-fig")).string()});
    EXPECT_EQ(f.exit_code, 0) << f.err;
    return read_csv(dir_ / (name + "-fig") / "fig6_1_steps.csv");
  };
  const Csv with_push = fig_of("push1", true);
  ASSERT_EQ(with_push.rows.size(), 8u);
  EXPECT_EQ(with_push.rows[4][2], steps.rows[4][2]);
  const Csv without = fig_of("push0", false);
  ASSERT_EQ(without.rows.size(), 8u);
  EXPECT_NE(without.rows[4][2], steps.rows[4][2]);
}

TEST_F(BenchCli, Fig61WithoutCorridorEventsSpacesTheStepsEvenly) {
  const fs::path yaml = dir_ / "free.yaml";
  std::ofstream(yaml) << "dim: 2\nmap: {builtin: thesis-free, seed: 1}\n"
                         "robots: {count: 8, seed: 1}\nheuristic: euclidean\nmax_steps: 400\n";
  const fs::path out = dir_ / "fig61free";
  const CliResult r = run_cli(dir_, {"bench", "fig6.1", "--scenario", yaml.string(), "--size",
                                     "160x200", "--out", out.string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  ASSERT_EQ(slurp(out / "run" / "events.jsonl").find("corridor_entered"), std::string::npos);
  EXPECT_NE(r.err.find("evenly spaced"), std::string::npos) << r.err;
  EXPECT_EQ(line_count(r.err), 1) << r.err;
  const Csv steps = read_csv(out / "fig6_1_steps.csv");
  ASSERT_EQ(steps.rows.size(), 8u);
  const int last = std::stoi(steps.rows[7][2]);
  for (std::size_t i = 0; i < 8; ++i) {
    const double even = static_cast<double>(i) * last / 7.0;
    EXPECT_LE(std::abs(std::stoi(steps.rows[i][2]) - even), 0.5) << i;
  }
  const auto [w, h] = png_size(out / "fig6_1.png");
  EXPECT_EQ(w, 4 * 160 + 5 * 8);
  EXPECT_EQ(h, 2 * (30 + 200) + 3 * 8);
}

// Seed 1's first six missions: both modes, and mission 6 gets a fail event (asserted below, so a
// change of the draws shows here).
TEST_F(BenchCli, StressSixMissionsDrawBothModesAndAFailureAndAreRepeatable) {
  const fs::path out = dir_ / "stress";
  const CliResult r =
      run_cli(dir_, {"bench", "stress", "--missions", "6", "--jobs", "2", "--max-robots", "40",
                     "--max-steps", "200", "--out", out.string()});
  ASSERT_EQ(r.exit_code, 0) << r.err << r.out;
  EXPECT_TRUE(r.out.ends_with(out.string() + "\n")) << r.out;
  EXPECT_NE(r.out.find("violations: 0"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("near miss min_separation: "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("near miss min_clearance: "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("\nmode centralized: "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("\nmode decentralized: "), std::string::npos) << r.out;
  const Csv csv = read_csv(out / "stress.csv");
  EXPECT_EQ(csv.header,
            "mission,dim,map,map_seed,robots,seed,heuristic,mode,loss,dup,fail_step,fail_count,"
            "status,steps,violations,min_separation,min_clearance,cancelled_steps");
  ASSERT_EQ(csv.rows.size(), 6u);
  // partitioned: a failure split the team, a valid outcome.
  const std::set<std::string> statuses{"reached", "rendezvous", "stalled", "max_steps",
                                       "partitioned"};
  const std::set<std::string> maps2{"thesis-free", "thesis-sparse", "thesis-dense"};
  const std::set<std::string> maps3{"3d-free", "3d-sparse", "3d-window", "3d-dense"};
  std::set<std::string> modes;
  int with_failure = 0;
  for (std::size_t i = 0; i < 6; ++i) {
    const auto& row = csv.rows[i];
    ASSERT_EQ(row.size(), 18u);
    EXPECT_EQ(row[0], std::to_string(i + 1));  // mission order
    EXPECT_TRUE(row[1] == "2" ? maps2.count(row[2]) : maps3.count(row[2])) << row[1] << row[2];
    EXPECT_GE(std::stoi(row[4]), 10);
    EXPECT_LE(std::stoi(row[4]), 40);
    EXPECT_TRUE(row[6] == "geodesic" || row[6] == "euclidean") << row[6];
    modes.insert(row[7]);
    const double loss = std::stod(row[8]), dup = std::stod(row[9]);
    if (row[7] == "centralized") {
      EXPECT_EQ(loss, 0.0);
      EXPECT_EQ(dup, 0.0);
      EXPECT_EQ(row[17], "");  // no cancelled_steps without a network
    } else {
      ASSERT_EQ(row[7], "decentralized");
      EXPECT_TRUE(loss == 0.0 || loss == 0.05 || loss == 0.1 || loss == 0.2) << loss;
      EXPECT_TRUE(dup == 0.0 || dup == 0.05) << dup;
      EXPECT_GE(std::stoi(row[17]), 0);
    }
    const int fails = std::stoi(row[11]);
    EXPECT_GE(fails, 0);
    EXPECT_LE(fails, 3);
    if (fails > 0) {
      ++with_failure;
      EXPECT_GE(std::stoi(row[10]), 1);
      EXPECT_LE(std::stoi(row[10]), 60);  // the first 30% of 200 steps
    } else {
      EXPECT_EQ(row[10], "");
    }
    EXPECT_TRUE(statuses.count(row[12])) << row[12];
    EXPECT_GT(std::stoi(row[13]), 0);
    EXPECT_LE(std::stoi(row[13]), 200);
    EXPECT_EQ(row[14], "0");
    EXPECT_GE(std::stod(row[15]), 2.0);  // r = 1 on every built-in map
    EXPECT_GE(std::stod(row[16]), 1.0);
  }
  EXPECT_EQ(modes, (std::set<std::string>{"centralized", "decentralized"}));
  EXPECT_GE(with_failure, 1);
  // Clean missions leave no run folder behind.
  EXPECT_TRUE(fs::is_empty(out / "runs"));

  // The same seed draws the same missions; --keep keeps their folders, whose scenarios say the
  // mode and the failure, and whose summaries say the network of decentralized missions.
  const fs::path again = dir_ / "stress2";
  const CliResult k =
      run_cli(dir_, {"bench", "stress", "--missions", "6", "--jobs", "2", "--max-robots", "40",
                     "--max-steps", "200", "--keep", "--out", again.string()});
  ASSERT_EQ(k.exit_code, 0) << k.err;
  const Csv csv2 = read_csv(again / "stress.csv");
  ASSERT_EQ(csv2.rows.size(), 6u);
  for (std::size_t i = 0; i < 6; ++i) {
    EXPECT_EQ(csv2.rows[i], csv.rows[i]);
    const fs::path run = again / "runs" / ("mission-" + std::to_string(i + 1));
    const std::string yaml = slurp(run.string() + ".yaml");
    EXPECT_NE(yaml.find("mode: " + csv.rows[i][7]), std::string::npos) << yaml;
    EXPECT_EQ(yaml.find("fail: {step: ") != std::string::npos, csv.rows[i][11] != "0") << yaml;
    const std::string summary = slurp(run / "summary.json");
    if (csv.rows[i][7] == "decentralized") {
      EXPECT_EQ(network_value(summary, "loss"), std::stod(csv.rows[i][8])) << summary;
      EXPECT_EQ(network_value(summary, "dup"), std::stod(csv.rows[i][9])) << summary;
    }
  }
  EXPECT_EQ(folders(again / "runs").size(), 6u);
}

TEST_F(BenchCli, Fig61AndStressBadOptionsExitTwoWithOneLine) {
  const std::vector<std::vector<std::string>> cases{
      {"stress", "--missions", "0"},   {"stress", "--dims", "4"},
      {"stress", "--dims", "2,2"},     {"stress", "--jobs", "0"},
      {"stress", "--max-robots", "5"}, {"stress", "--max-robots", "201"},
      {"stress", "--max-steps", "0"},  {"stress", "--seed", "x"},
      {"fig6.1", "--size", "10x10"},   {"fig6.1", "--size", "wide"},
      {"fig6.1", "--seed", "-1"},      {"fig6.1", "--scenario", "/no/such.yaml"},
  };
  for (const auto& c : cases) {
    const fs::path out = dir_ / "bad";
    fs::remove_all(out);
    std::vector<std::string> args{"bench", c[0], "--out", out.string(), c[1], c[2]};
    const CliResult r = run_cli(dir_, args);
    EXPECT_EQ(r.exit_code, 2) << c[0] << " " << c[1] << " " << c[2] << ": " << r.err;
    EXPECT_EQ(line_count(r.err), 1) << r.err;
    EXPECT_EQ(r.out, "");
    EXPECT_FALSE(fs::exists(out)) << c[1];
  }
  // --help says what each mission draws.
  const CliResult help = run_cli(dir_, {"bench", "stress", "--help"});
  EXPECT_EQ(help.exit_code, 0);
  EXPECT_NE(help.out.find("message loss"), std::string::npos) << help.out;
}

// bench doors (issue 18): both grid maps, both modes with one push per step; the decentralized
// trajectories are compared with the centralized ones, reached runs are deleted, the others kept.
TEST_F(BenchCli, DoorsBothModesCompareTrajectories) {
  const fs::path out = dir_ / "doors";
  const CliResult r = run_cli(dir_, {"bench", "doors", "--seeds", "1", "--robots", "6",
                                     "--mode", "centralized,decentralized", "--pushes", "1",
                                     "--max-steps", "40", "--out", out.string()});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("bench doors: 4 of 4 missions"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("same trajectory 1/1"), std::string::npos) << r.out;
  const Csv csv = read_csv(out / "results.csv");
  EXPECT_EQ(csv.header,
            "map,seed,robots,robot_seed,mode,status,steps,violations,wall_s,final_mean_distance,"
            "frontier_x,frontier_y,frontier_cell,same_trajectory");
  ASSERT_EQ(csv.rows.size(), 4u);
  const std::vector<std::string> maps{"rooms", "rooms", "maze", "maze"};
  for (std::size_t i = 0; i < 4; ++i) {
    const auto& row = csv.rows[i];
    ASSERT_EQ(row.size(), 14u);
    EXPECT_EQ(row[0], maps[i]);
    EXPECT_EQ(row[1], "1");
    EXPECT_EQ(row[2], "6");
    EXPECT_EQ(row[4], i % 2 ? "decentralized" : "centralized");
    EXPECT_EQ(row[7], "0");
    EXPECT_EQ(row[13], i % 2 ? "yes" : "");
    // frontier_cell: the room (pitch 40) or maze cell (pitch 4) of the last frontier.
    const int pitch = i < 2 ? 40 : 4;
    EXPECT_EQ(row[12], std::to_string(int(std::floor(std::stod(row[10]) / pitch))) + ";" +
                           std::to_string(int(std::floor(std::stod(row[11]) / pitch))));
    // Only missions that did not reach the goal keep their run folder.
    const std::string name = row[0] + "-s1-n6-" + row[4];
    EXPECT_EQ(fs::exists(out / "runs" / name), row[5] != "reached") << name;
  }
  for (const std::size_t i : {0u, 2u}) {
    EXPECT_EQ(csv.rows[i][5], csv.rows[i + 1][5]);
    EXPECT_EQ(csv.rows[i][6], csv.rows[i + 1][6]);
  }
  if (fs::exists(out / "runs" / "maze-s1-n6-centralized.yaml")) {
    const std::string sc = slurp(out / "runs" / "maze-s1-n6-centralized.yaml");
    EXPECT_NE(sc.find("map: {builtin: maze, seed: 1, corridor: 3}"), std::string::npos) << sc;
  }
}

TEST_F(BenchCli, DoorsBadOptionsExitTwoWithOneLine) {
  const std::vector<std::pair<std::string, std::string>> cases{
      {"--maps", "thesis-dense"}, {"--seeds", "5-2"},    {"--seeds", "x"},
      {"--robots", "0"},          {"--mode", "dds"},     {"--door", "2"},
      {"--corridor", "101"},      {"--pushes", "0"},     {"--pushes", "1,2"},
      {"--jobs", "0"},            {"--max-steps", "0"},
  };
  for (const auto& [opt, value] : cases) {
    const fs::path out = dir_ / "bad";
    const CliResult r = run_cli(dir_, {"bench", "doors", "--out", out.string(), opt, value});
    EXPECT_EQ(r.exit_code, 2) << opt << " " << value << ": " << r.err;
    EXPECT_EQ(line_count(r.err), 1) << r.err;
    EXPECT_EQ(r.out, "");
    EXPECT_FALSE(fs::exists(out)) << opt;
  }
}

}  // namespace
}  // namespace ripsnav::test
