// End-to-end missions through `ripsnav run` (and `ripsnav check` on their run folders): the
// acceptance cases of the centralized planner.
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>

#include "cli_runner.hpp"

namespace ripsnav::test {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;

const std::string kMissions = std::string(RIPSNAV_SOURCE_DIR) + "/tests/data/missions/";
const std::string kPresets = std::string(RIPSNAV_SOURCE_DIR) + "/maps/presets/";

struct Csv {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  int col(const std::string& name) const {
    for (std::size_t i = 0; i < header.size(); ++i)
      if (header[i] == name) return static_cast<int>(i);
    ADD_FAILURE() << "no column " << name;
    return 0;
  }
};

Csv read_csv(const fs::path& p) {
  Csv c;
  std::istringstream in(slurp(p));
  std::string line;
  auto split = [](const std::string& s) {
    std::vector<std::string> out;
    std::string cur;
    for (char ch : s) {
      if (ch == ',') {
        out.push_back(cur);
        cur.clear();
      } else {
        cur += ch;
      }
    }
    out.push_back(cur);
    return out;
  };
  if (std::getline(in, line)) c.header = split(line);
  while (std::getline(in, line))
    if (!line.empty()) c.rows.push_back(split(line));
  return c;
}

class RunCli : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = scratch_dir("run_cli"); }
  void TearDown() override {
    if (!HasFailure()) fs::remove_all(dir_);
  }
  // Runs a mission into dir_/name and returns its summary.
  json mission(const std::string& name, std::vector<std::string> args,
               const std::vector<std::string>& env = {}) {
    const fs::path out = dir_ / name;
    args.insert(args.begin(), "run");
    args.insert(args.end(), {"--out", out.string(), "--quiet"});
    const CliResult r = run_cli(dir_, args, env);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(r.out, out.string() + "\n");  // the last (only) stdout line is the run folder
    return json::parse(slurp(out / "summary.json"));
  }
  void expect_check_clean(const std::string& name) {
    const CliResult r = run_cli(dir_, {"check", (dir_ / name).string()});
    EXPECT_EQ(r.exit_code, 0) << r.out << r.err;
  }
  fs::path dir_;
};

TEST_F(RunCli, TrajectoryIsByteIdenticalAtAnyThreadCount) {
  std::string first;
  for (const char* threads : {"1", "2", "3", "7"}) {
    const std::string name = std::string("t") + threads;
    mission(name, {kPresets + "thesis-dense.yaml", "--max-steps", "40"},
            {std::string("OMP_NUM_THREADS=") + threads});
    const std::string traj = slurp(dir_ / name / "trajectory.csv");
    ASSERT_FALSE(traj.empty());
    if (first.empty()) first = traj;
    EXPECT_EQ(traj, first) << "OMP_NUM_THREADS=" << threads;
    EXPECT_EQ(slurp(dir_ / name / "paths.csv"), slurp(dir_ / "t1" / "paths.csv"));
  }
}

// The CI slice of the thesis grid: 35 robots x 3 maps x 3 robot seeds, default heuristic.
class ThesisMaps : public RunCli, public ::testing::WithParamInterface<std::tuple<std::string, int>> {};

TEST_P(ThesisMaps, Reached35RobotsWithoutViolations) {
  const auto& [map, seed] = GetParam();
  const std::string name = map + "-" + std::to_string(seed);
  const json s = mission(name, {kPresets + map + ".yaml", "--seed", std::to_string(seed)});
  EXPECT_EQ(s["status"], "reached") << name << " after " << s["steps"] << " steps";
  EXPECT_EQ(s["violations"], 0);
  EXPECT_LE(s["final_mean_distance"].get<double>(), s["goal_radius"].get<double>());
  EXPECT_GE(s["min_separation"].get<double>(), 2.0);
  EXPECT_GE(s["min_clearance"].get<double>(), 1.0);
  expect_check_clean(name);
}

INSTANTIATE_TEST_SUITE_P(Grid, ThesisMaps,
                         ::testing::Combine(::testing::Values("thesis-free", "thesis-sparse",
                                                              "thesis-dense"),
                                            ::testing::Values(1, 2, 3)),
                         [](const auto& info) {
                           std::string n = std::get<0>(info.param) + "_s" +
                                           std::to_string(std::get<1>(info.param));
                           for (char& c : n)
                             if (c == '-') c = '_';
                           return n;
                         });

// The default: several pushes per step. pushes.csv has one row per push (steps.csv's `pushes`),
// paths.csv's push column follows it, the timed run folder checks clean, and the run is the same
// at 1 and 3 threads.
TEST_F(RunCli, SeveralPushesPerStepAreRecordedAndChecked) {
  const json s = mission("multi", {kPresets + "thesis-dense.yaml", "--max-steps", "20"},
                         {"OMP_NUM_THREADS=1"});
  mission("multi3", {kPresets + "thesis-dense.yaml", "--max-steps", "20"}, {"OMP_NUM_THREADS=3"});
  EXPECT_EQ(s["violations"], 0);
  // Bit-identical at any thread count, schedule included.
  for (const char* f : {"trajectory.csv", "paths.csv", "pushes.csv"})
    EXPECT_EQ(slurp(dir_ / "multi" / f), slurp(dir_ / "multi3" / f)) << f;
  const Csv st = read_csv(dir_ / "multi" / "steps.csv");
  const Csv pu = read_csv(dir_ / "multi" / "pushes.csv");
  const Csv pa = read_csv(dir_ / "multi" / "paths.csv");
  std::map<int, int> pushes_of, max_push_of;
  int total = 0, several = 0;
  for (const auto& row : st.rows) {
    const int n = std::stoi(row[static_cast<std::size_t>(st.col("pushes"))]);
    pushes_of[std::stoi(row[0])] = n;
    total += n;
    several += n >= 2;
  }
  EXPECT_GT(several, 5);
  EXPECT_EQ(s["pushes_total"], total);
  ASSERT_EQ(static_cast<int>(pu.rows.size()), total);
  for (const auto& row : pu.rows) EXPECT_LT(std::stoi(row[1]), pushes_of[std::stoi(row[0])]);
  for (const auto& row : pa.rows) {
    const int step = std::stoi(row[0]), push = std::stoi(row[1]);
    max_push_of[step] = std::max(max_push_of[step], push);
  }
  for (const auto& [step, p] : max_push_of) EXPECT_EQ(p + 1, pushes_of[step]) << "step " << step;
  expect_check_clean("multi");
}

// Regression from the stress benchmark: a robot whose only motion-clear tree was itself took a
// one-robot path (tail = head) away from the team. A one-robot path now needs the node anchored.
TEST_F(RunCli, StressRegressionOneRobotPathStaysConnected) {
  const json s = mission("stress", {kMissions + "stress_sparse_s7_200.yaml", "--pushes", "1"});
  EXPECT_EQ(s["violations"], 0);
  EXPECT_NE(s["status"], "violation");
  EXPECT_GT(s["steps"].get<int>(), 487);  // past the step that used to disconnect the team
  expect_check_clean("stress");
}

// The grid's one miss before the bridge rule (thesis-sparse, 100 robots, seed 1): 8 robots start
// behind an obstacle corner, linked to the team only by a sensing edge a body cannot travel
// (robots 61-18). Every robot between that edge and the goal became a cut vertex: at step 264
// no candidate progressed (fixed point, `rendezvous`; since the swept-clearance reuse fix the
// team gets there one step later). The bridge step puts a robot on the
// fence node of {18, 61}, which both see along swept-clear lines; then the team gathers.
TEST_F(RunCli, BridgeJoinsMotionComponentsAndTheTeamGathers) {
  const json s = mission("bridge", {kPresets + "thesis-sparse.yaml", "--robots", "100", "--seed", "1",
                                    "--pushes", "1"});
  EXPECT_EQ(s["status"], "reached") << "after " << s["steps"] << " steps";
  EXPECT_EQ(s["violations"], 0);
  const std::string events = slurp(dir_ / "bridge" / "events.jsonl");
  EXPECT_NE(events.find(R"({"event":"bridge","step":265})"), std::string::npos) << events;
  EXPECT_NE(events.find(R"("event":"gathered")"), std::string::npos);
  expect_check_clean("bridge");
}

// Inside a corridor 5 wide and 30 long no fence node fits: the team passes in single file on
// degenerate-0 frontiers and re-forms the lattice (fence frontiers) beyond it.
TEST_F(RunCli, CorridorPassedInSingleFileThenReformed) {
  const json s = mission("corridor", {kMissions + "corridor.yaml", "--pushes", "1"});
  EXPECT_EQ(s["status"], "reached");
  EXPECT_EQ(s["violations"], 0);
  const Csv st = read_csv(dir_ / "corridor" / "steps.csv");
  const int kind = st.col("frontier_kind"), fx = st.col("frontier_x"), fy = st.col("frontier_y");
  int inside = 0, fence_after = 0;
  bool passed = false;
  for (const auto& row : st.rows) {
    const double x = std::stod(row[fx]), y = std::stod(row[fy]);
    if (x > 47.5 && x < 52.5 && y > 60 && y < 90) {
      ++inside;
      EXPECT_EQ(row[kind], "degenerate-0") << "step " << row[0];
    }
    if (y > 90) passed = true;
    if (passed && row[kind] == "fence") ++fence_after;
  }
  EXPECT_GE(inside, 3);
  EXPECT_GE(fence_after, 10);
  expect_check_clean("corridor");
}

TEST_F(RunCli, ConcaveTrapStallsWithEuclideanAndIsEscapedWithGeodesic) {
  const json e = mission("euclid", {kMissions + "trap.yaml", "--heuristic", "euclidean"});
  EXPECT_EQ(e["status"], "stalled");
  EXPECT_EQ(e["violations"], 0);
  const json g = mission("geo", {kMissions + "trap.yaml", "--heuristic", "geodesic"});
  EXPECT_EQ(g["status"], "reached");
  EXPECT_EQ(g["violations"], 0);
}

// Tetrahedral fences in open space; the slab (z in [28, 32]) is first crossed by a 1- or
// 0-degenerate frontier through its opening, since the lattice cannot pass in formation.
TEST_F(RunCli, ThreeDimensionalWindow) {
  const json s = mission("w3", {kMissions + "window3d.yaml", "--pushes", "1"});
  EXPECT_EQ(s["status"], "reached");
  EXPECT_EQ(s["violations"], 0);
  const Csv st = read_csv(dir_ / "w3" / "steps.csv");
  const int kind = st.col("frontier_kind"), fz = st.col("frontier_z"), fence = st.col("fence");
  int tetra_fences = 0;
  std::string first_above;
  for (const auto& row : st.rows) {
    if (first_above.empty() && std::stod(row[fz]) > 32) first_above = row[kind];
    if (row[kind] == "fence" && std::count(row[fence].begin(), row[fence].end(), ';') == 2)
      ++tetra_fences;
  }
  EXPECT_TRUE(first_above == "degenerate-1" || first_above == "degenerate-0") << first_above;
  EXPECT_GE(tetra_fences, 20);
  expect_check_clean("w3");
}

TEST_F(RunCli, RealMovingAiMap) {
  const json s = mission("den520d", {kPresets + "den520d.yaml"});
  EXPECT_EQ(s["status"], "reached");
  EXPECT_EQ(s["violations"], 0);
}

TEST_F(RunCli, RunFolderContents) {
  const json s = mission("folder", {kMissions + "trap.yaml", "--max-steps", "5"});
  EXPECT_EQ(s["status"], "max_steps");
  EXPECT_EQ(s["steps"], 5);
  for (const char* f : {"scenario.resolved.yaml", "world.json", "trajectory.csv", "steps.csv",
                        "paths.csv", "events.jsonl", "summary.json"})
    EXPECT_TRUE(fs::exists(dir_ / "folder" / f)) << f;
  const Csv traj = read_csv(dir_ / "folder" / "trajectory.csv");
  EXPECT_EQ(traj.header, (std::vector<std::string>{"step", "robot", "x", "y", "state"}));
  EXPECT_EQ(traj.rows.size(), 6u * 20u);  // steps 0..5, 20 robots
  const Csv st = read_csv(dir_ / "folder" / "steps.csv");
  EXPECT_EQ(st.rows.size(), 5u);
  for (const char* key : {"schema", "status", "steps", "robots", "dim", "seed", "map_seed", "radius",
                          "robot_radius", "delta", "goal", "goal_radius", "final_mean_distance",
                          "final_max_distance", "makespan_s", "compute_ms_total",
                          "compute_ms_per_step", "certify_ms_total", "violations"})
    EXPECT_TRUE(s.contains(key)) << key;
}

// --- Scenario events ---------------------------------------------------------------------------

void write_file(const fs::path& p, const std::string& text) { std::ofstream(p) << text; }

// Five robots in a line, 8 apart (R = 10): every inner robot is a bridge.
const char* kLine = "x,y\n0,0\n8,0\n16,0\n24,0\n32,0\n";

std::string line_scenario(const std::string& events) {
  return "dim: 2\nmap: {builtin: thesis-free, seed: 1}\nradius: 10\ndelta: 1.5\n"
         "robots: {positions: line.csv, radius: 1.0}\ngoal: {position: [16, 60], radius: auto}\n"
         "heuristic: euclidean\nmax_steps: 2000\nevents:\n" +
         events;
}

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

bool has_line_starting(const std::string& text, const std::string& prefix) {
  for (const auto& l : lines_of(text))
    if (l.rfind(prefix, 0) == 0) return true;
  return false;
}

// Fail, insert and goal events in one mission: certified at every step, accepted by check,
// failed robots listed at every step, inserted ones from their step on, byte-identical output.
// --trajectory-every K keeps step 0, the multiples of K and the last step, each exactly as the
// full trajectory has it; check refuses such a folder (it needs every step), render draws it.
TEST_F(RunCli, TrajectoryEveryKStepsKeepsThoseStepsExactly) {
  const json full = mission("full", {kPresets + "thesis-dense.yaml", "--max-steps", "23"});
  const json some = mission("some", {kPresets + "thesis-dense.yaml", "--max-steps", "23",
                                     "--trajectory-every", "5"});
  const json ends = mission("ends", {kPresets + "thesis-dense.yaml", "--max-steps", "23",
                                     "--trajectory-every", "0"});
  ASSERT_EQ(full["steps"], 23);
  EXPECT_FALSE(full.contains("trajectory_every"));
  EXPECT_EQ(some["trajectory_every"], 5);
  EXPECT_EQ(ends["trajectory_every"], 0);
  EXPECT_EQ(slurp(dir_ / "some" / "paths.csv"), slurp(dir_ / "full" / "paths.csv"));
  const auto rows_of = [&](const std::string& run, const std::vector<std::string>& steps) {
    std::string out;
    for (const std::string& line : lines_of(slurp(dir_ / run / "trajectory.csv")))
      for (const std::string& st : steps)
        if (line.rfind(st + ",", 0) == 0) out += line + "\n";
    return out;
  };
  const std::vector<std::string> kept{"0", "5", "10", "15", "20", "23"};
  const std::string want = rows_of("full", kept);
  EXPECT_EQ(rows_of("some", kept), want);
  EXPECT_EQ(lines_of(slurp(dir_ / "some" / "trajectory.csv")).size(), 1 + 6 * 35u);
  EXPECT_EQ(rows_of("ends", {"0", "23"}), rows_of("full", {"0", "23"}));
  EXPECT_EQ(lines_of(slurp(dir_ / "ends" / "trajectory.csv")).size(), 1 + 2 * 35u);
  const CliResult c = run_cli(dir_, {"check", (dir_ / "some").string()});
  EXPECT_EQ(c.exit_code, 2);
  EXPECT_NE(c.err.find("summary.json"), std::string::npos) << c.err;
  EXPECT_NE(c.err.find("--trajectory-every 1"), std::string::npos) << c.err;
  const CliResult r = run_cli(dir_, {"render", (dir_ / "some").string(), "--size", "64x48"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  int frames = 0;
  for (const auto& e : fs::directory_iterator(dir_ / "some" / "frames")) frames += e.path().extension() == ".png";
  EXPECT_EQ(frames, 6);
}

TEST_F(RunCli, EventsAreCertifiedCheckedAndDeterministic) {
  write_file(dir_ / "ev.yaml",
             "dim: 2\nmap: {builtin: thesis-free, seed: 1}\nradius: 10\ndelta: 1.5\n"
             "robots: {count: 15, radius: 1.0, start: [0, 0], seed: 2}\n"
             "goal: {position: [0, 70], radius: auto}\nheuristic: geodesic\nmax_steps: 2000\n"
             "events:\n  - fail: {step: 4, count: 2}\n  - insert: {step: 8, count: 3}\n"
             "  - goal: {step: 20, position: [40, 60]}\n");
  // One push per step: the mission must still run when the goal moves at step 20.
  const json s = mission("ev1", {(dir_ / "ev.yaml").string(), "--pushes", "1"}, {"OMP_NUM_THREADS=1"});
  mission("ev3", {(dir_ / "ev.yaml").string(), "--pushes", "1"}, {"OMP_NUM_THREADS=3"});
  EXPECT_EQ(slurp(dir_ / "ev1" / "trajectory.csv"), slurp(dir_ / "ev3" / "trajectory.csv"));
  EXPECT_EQ(s["status"], "reached");
  EXPECT_EQ(s["violations"], 0);
  EXPECT_EQ(s["robots"], 18);
  EXPECT_EQ(s["goal"], json::parse("[40, 60]"));
  expect_check_clean("ev1");
  const std::string events = slurp(dir_ / "ev1" / "events.jsonl");
  EXPECT_TRUE(has_line_starting(events, R"({"event":"fail","step":4,"robots":[)")) << events;
  EXPECT_TRUE(has_line_starting(events, R"({"event":"insert","step":8,"robots":[15,16,17],)"))
      << events;
  EXPECT_TRUE(has_line_starting(events, R"({"event":"goal","step":20,"position":[40,60]})"));
  const Csv traj = read_csv(dir_ / "ev1" / "trajectory.csv");
  std::map<int, int> robots, failed;
  for (const auto& row : traj.rows) {
    const int step = std::stoi(row[0]);
    ++robots[step];
    failed[step] += row[4] == "failed";
  }
  const int last = s["steps"].get<int>();
  ASSERT_GT(last, 20);
  for (int k = 0; k <= last; ++k) {
    EXPECT_EQ(robots[k], k < 8 ? 15 : 18) << "step " << k;
    EXPECT_EQ(failed[k], k < 4 ? 0 : 2) << "step " << k;
  }
}

TEST_F(RunCli, FailureOfABridgeRobotEndsPartitioned) {
  write_file(dir_ / "line.csv", kLine);
  // At the start of step 1, before the line re-forms.
  write_file(dir_ / "part.yaml", line_scenario("  - fail: {step: 1, robots: [2]}\n"));
  const json s = mission("part", {(dir_ / "part.yaml").string()});
  EXPECT_EQ(s["status"], "partitioned");
  EXPECT_EQ(s["violations"], 0);
  EXPECT_EQ(s["steps"], 1);
  const auto events = lines_of(slurp(dir_ / "part" / "events.jsonl"));
  EXPECT_NE(
      std::find(events.begin(), events.end(), R"({"event":"partitioned","step":1,"components":2})"),
      events.end());
  const Csv traj = read_csv(dir_ / "part" / "trajectory.csv");
  ASSERT_EQ(traj.rows.size(), 2u * 5u);  // step 1 is recorded: the failure shows
  EXPECT_EQ(traj.rows.back()[0], "1");
  EXPECT_EQ(traj.rows[5 + 2][4], "failed");
  const Csv st = read_csv(dir_ / "part" / "steps.csv");
  EXPECT_EQ(st.rows.back()[st.col("frontier_kind")], "none");
  // check declares the components as groups (the summary says partitioned) and accepts it.
  expect_check_clean("part");
}

TEST_F(RunCli, BadInsertPositionsAreRefusedWithWarnings) {
  write_file(dir_ / "line.csv", kLine);
  write_file(
      dir_ / "ins.yaml",
      line_scenario("  - insert: {step: 2, positions: [[8, 0.5], [100, 100], [16, 8.5]]}\n"));
  const fs::path out = dir_ / "ins";
  const CliResult r = run_cli(
      dir_, {"run", (dir_ / "ins.yaml").string(), "--out", out.string(), "--progress", "never"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("warning: step 2: insert at (8, 0.5) refused: body_overlap\n"),
            std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("warning: step 2: insert at (100, 100) refused: out_of_range\n"),
            std::string::npos);
  const std::string events = slurp(out / "events.jsonl");
  EXPECT_TRUE(has_line_starting(
      events, R"({"event":"insert_refused","step":2,"position":[8,0.5],"reason":"body_overlap"})"));
  EXPECT_TRUE(has_line_starting(events, R"({"event":"insert","step":2,"robots":[5],)")) << events;
  const json s = json::parse(slurp(out / "summary.json"));
  EXPECT_EQ(s["robots"], 6);
  EXPECT_EQ(s["violations"], 0);
  expect_check_clean("ins");
  // Frame 1 shows the plan of step 2, which may name robot 5 (not in frame 1 yet).
  const CliResult rr = run_cli(dir_, {"render", out.string(), "--from", "1", "--to", "2", "--size",
                                      "160x120", "--out", (dir_ / "frames").string()});
  EXPECT_EQ(rr.exit_code, 0) << rr.err;
}

TEST_F(RunCli, FailOfARobotThatCannotExistIsAnInputError) {
  write_file(dir_ / "line.csv", kLine);
  write_file(dir_ / "bad.yaml", line_scenario("  - fail: {step: 1, robots: [5]}\n"));
  const CliResult r =
      run_cli(dir_, {"run", (dir_ / "bad.yaml").string(), "--out", (dir_ / "bad").string()});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("events[0].fail.robots: robot 5 does not exist at step 1"),
            std::string::npos)
      << r.err;
}

TEST_F(RunCli, BadScenarioIsOneLineAndExitTwo) {
  const CliResult r = run_cli(dir_, {"run", (dir_ / "missing.yaml").string()});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.out, "");
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_NE(r.err.find("missing.yaml"), std::string::npos) << r.err;
}

// Issue 5 §3: whole missions give a byte-identical trajectory.csv in both modes, on a reliable
// network and on a lossy, duplicating one (the link layer retransmits), at any thread count.
TEST_F(RunCli, DecentralizedModeGivesTheCentralizedTrajectory) {
  const std::string sc = kPresets + "thesis-dense.yaml";
  // One push per step, as the decentralized runtime plans for now.
  const json c = mission("cen", {sc, "--robots", "20", "--max-steps", "60", "--pushes", "1"});
  const json d = mission("dec", {sc, "--robots", "20", "--max-steps", "60", "--mode", "decentralized"},
                         {"OMP_NUM_THREADS=1"});
  const json l = mission("lossy", {sc, "--robots", "20", "--max-steps", "60", "--mode", "decentralized",
                                   "--latency", "exp:0.5", "--loss", "0.1", "--dup", "0.05"},
                         {"OMP_NUM_THREADS=3"});
  const std::string traj = slurp(dir_ / "cen" / "trajectory.csv");
  EXPECT_EQ(slurp(dir_ / "dec" / "trajectory.csv"), traj);
  EXPECT_EQ(slurp(dir_ / "lossy" / "trajectory.csv"), traj);
  EXPECT_EQ(slurp(dir_ / "dec" / "paths.csv"), slurp(dir_ / "cen" / "paths.csv"));
  EXPECT_EQ(c["mode"], "centralized");
  EXPECT_EQ(d["mode"], "decentralized");
  EXPECT_EQ(c["messages_per_robot_per_step"], 0);
  EXPECT_GT(d["messages_per_robot_per_step"].get<double>(), 5.0);
  // Retransmissions, acks and repeated HELLOs cost messages; decisions do not change.
  EXPECT_GT(l["messages_per_robot_per_step"].get<double>(), d["messages_per_robot_per_step"].get<double>());
  EXPECT_EQ(l["cancelled_steps"], 0);
  EXPECT_EQ(d["status"], c["status"]);
  EXPECT_EQ(d["steps"], c["steps"]);
  const Csv st = read_csv(dir_ / "dec" / "steps.csv");
  ASSERT_FALSE(st.rows.empty());
  for (const char* col : {"messages", "messages_tree", "messages_tail", "converge_sim_ms"})
    EXPECT_GT(std::stod(st.rows[0][static_cast<std::size_t>(st.col(col))]), 0.0) << col;
  expect_check_clean("dec");
  expect_check_clean("lossy");
}

// --consensus flood (the thesis's flooding, for reproduction): the same trajectory, more
// messages in the frontier stage; a bad value is one clear error with exit code 2.
TEST_F(RunCli, FloodingConsensusGivesTheSameTrajectoryWithMoreMessages) {
  const std::string sc = kPresets + "thesis-sparse.yaml";
  const std::vector<std::string> base = {sc, "--robots", "25", "--max-steps", "40", "--mode", "decentralized"};
  auto with = [&](std::vector<std::string> extra) {
    std::vector<std::string> v = base;
    v.insert(v.end(), extra.begin(), extra.end());
    return v;
  };
  const json t = mission("tree", base);
  const json f = mission("flood", with({"--consensus", "flood"}));
  EXPECT_EQ(slurp(dir_ / "flood" / "trajectory.csv"), slurp(dir_ / "tree" / "trajectory.csv"));
  EXPECT_GT(f["messages_per_robot_per_step"].get<double>(), t["messages_per_robot_per_step"].get<double>());
  const Csv ft = read_csv(dir_ / "flood" / "steps.csv"), tt = read_csv(dir_ / "tree" / "steps.csv");
  ASSERT_FALSE(ft.rows.empty());
  const auto frontier = [](const Csv& c) { return std::stod(c.rows[0][static_cast<std::size_t>(c.col("messages_frontier"))]); };
  EXPECT_GT(frontier(ft), 2 * frontier(tt));
  const CliResult bad = run_cli(dir_, {"run", sc, "--mode", "decentralized", "--consensus", "gossip",
                                       "--out", (dir_ / "bad").string()});
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("--consensus"), std::string::npos) << bad.err;
}

// --pushes and --motion override the scenario's planner keys (and reach the resolved scenario).
TEST_F(RunCli, PushesAndMotionOverrideThePlannerKeys) {
  const std::string sc = kPresets + "thesis-free.yaml";
  mission("over", {sc, "--robots", "8", "--max-steps", "3", "--pushes", "2", "--motion", "sequential"});
  const std::string yaml = slurp(dir_ / "over" / "scenario.resolved.yaml");
  EXPECT_NE(yaml.find("\n  pushes: 2\n  motion: sequential\n"), std::string::npos) << yaml;
  for (const char* bad : {"0", "x", "2.5"}) {
    const CliResult r = run_cli(dir_, {"run", sc, "--pushes", bad, "--out", (dir_ / "bad").string()});
    EXPECT_EQ(r.exit_code, 2) << bad;
    EXPECT_EQ(r.err, std::string("--pushes: expected auto or an integer in [1, 100000], got '") + bad + "'\n");
  }
}

// Scenario events in the decentralized mode: failed robots go silent (their bodies stay), new
// robots join the network, the goal moves; the same trajectory as the centralized mission.
TEST_F(RunCli, DecentralizedEventsMatchCentralized) {
  write_file(dir_ / "ev.yaml",
             "dim: 2\nmap: {builtin: thesis-free, seed: 1}\nradius: 10\ndelta: 1.5\n"
             "robots: {count: 15, radius: 1.0, start: [0, 0], seed: 2}\n"
             "goal: {position: [0, 70], radius: auto}\nheuristic: geodesic\nmax_steps: 2000\n"
             "events:\n  - fail: {step: 4, count: 2}\n  - insert: {step: 8, count: 3}\n"
             "  - goal: {step: 20, position: [40, 60]}\n");
  const json c = mission("evc", {(dir_ / "ev.yaml").string(), "--pushes", "1"});
  const json d = mission("evd", {(dir_ / "ev.yaml").string(), "--mode", "decentralized", "--loss", "0.05"});
  EXPECT_EQ(d["status"], "reached");
  EXPECT_EQ(d["robots"], 18);
  EXPECT_EQ(slurp(dir_ / "evd" / "trajectory.csv"), slurp(dir_ / "evc" / "trajectory.csv"));
  expect_check_clean("evd");
}

TEST_F(RunCli, BadNetworkFlagsAreOneLineAndExitTwo) {
  for (const std::vector<std::string>& extra :
       {std::vector<std::string>{"--latency", "gauss:1"}, {"--loss", "1.5"}, {"--latency", "uniform:2:1"}}) {
    std::vector<std::string> args{"run", "--mode", "decentralized", "--max-steps", "1"};
    args.insert(args.end(), extra.begin(), extra.end());
    const CliResult r = run_cli(dir_, args);
    EXPECT_EQ(r.exit_code, 2) << extra[0] << " " << extra[1];
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  }
}

}  // namespace
}  // namespace ripsnav::test
