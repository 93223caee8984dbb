// The mission API end to end: a Session opened for a scenario's mode runs the same mission as
// `ripsnav run`, byte for byte, and its step-by-step view agrees with the run folder.
#include "coordination/modes/local_planners.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "coordination/mission/run_io.hpp"
#include "maps/input_error.hpp"
#include "tests/cli/cli_runner.hpp"

namespace ripsnav::test {
namespace {

namespace fs = std::filesystem;

constexpr const char* kScenario =
    "dim: 2\nmap: {builtin: thesis-free, seed: 1}\nradius: 10\ndelta: 1.5\n"
    "robots: {count: 12, radius: 1.0, start: [0, 0], seed: 4}\n"
    "goal: {position: [0, 70], radius: auto}\nheuristic: geodesic\nmax_steps: 60\n"
    "events:\n  - fail: {step: 3, count: 1}\n  - insert: {step: 6, count: 2}\n";

// steps.csv without its timing columns (compute_ms, certify_ms: 9th and 10th).
std::string untimed_steps(const fs::path& p) {
  std::istringstream in(slurp(p));
  std::string line, out;
  std::vector<std::uint8_t> timing;  // per column: a wall-clock time, dropped
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    std::stringstream ls(line);
    for (std::string c; std::getline(ls, c, ',');) cells.push_back(c);
    if (timing.empty())
      for (const auto& c : cells) timing.push_back(c == "compute_ms" || c == "certify_ms");
    for (std::size_t i = 0; i < cells.size(); ++i)
      if (i >= timing.size() || !timing[i]) out += cells[i] + ",";
    out += "\n";
  }
  return out;
}

class LocalPlanners : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = scratch_dir("local_planners");
    std::ofstream(dir_ / "s.yaml") << kScenario;
  }
  fs::path dir_;
};

// The default mission (`ripsnav run` without a scenario) with the given planner keys.
Scenario default_mission(const std::string& planner_keys) {
  return parse_scenario(
      "dim: 2\nmap: {builtin: thesis-dense, seed: 1}\nrobots: {count: 35, seed: 1}\n"
      "heuristic: geodesic\nmode: centralized\nmax_steps: 5000\nplanner: {" + planner_keys + "}\n",
      "thesis-dense");
}

std::uint64_t fnv1a(const std::string& text) {
  std::uint64_t h = 0xcbf29ce484222325ull;
  for (const unsigned char c : text) h = (h ^ c) * 0x100000001b3ull;
  return h;
}

TEST_F(LocalPlanners, OnePushSequentialReproducesTheSinglePushMissions) {
  // trajectory.csv of the default mission before timed schedules (commit f042beb, 205 steps):
  // its FNV-1a hash and size. `pushes: 1` with `motion: sequential` is that mission.
  SessionOptions o;
  o.out = (dir_ / "seq").string();
  Session session = open_session(default_mission("pushes: 1, motion: sequential"), o);
  const MissionSummary& sum = session.run();
  EXPECT_EQ(sum.status, MissionStatus::Reached);
  EXPECT_EQ(sum.steps, 205);
  EXPECT_EQ(sum.pushes_total, 205);
  const std::string traj = slurp(dir_ / "seq" / "trajectory.csv");
  EXPECT_EQ(traj.size(), 369149u);
  EXPECT_EQ(fnv1a(traj), 0x723f4fef4fa4edabull);
  // Sequential times: each move starts when the one before ended.
  for (const auto& st : read_paths<2>((dir_ / "seq" / "paths.csv").string()))
    for (std::size_t k = 1; k < st.moves.size(); ++k)
      ASSERT_EQ(st.moves[k].t_start, st.moves[k - 1].t_end) << "step " << st.step;
}

TEST_F(LocalPlanners, MotionNeverChangesPositions) {
  // With one push per step, concurrent motion gives the sequential mission's positions and
  // paths; only the times (and so the durations) differ, and never exceed the sequential ones.
  std::string traj[2], moves[2];
  double makespan[2] = {0, 0};
  const char* keys[2] = {"pushes: 1, motion: sequential", "pushes: 1, motion: concurrent"};
  std::vector<std::vector<StepMoves<2>>> paths(2);
  for (int m = 0; m < 2; ++m) {
    SessionOptions o;
    o.out = (dir_ / std::to_string(m)).string();
    Session session = open_session(default_mission(keys[m]), o);
    makespan[m] = session.run().makespan_s;
    traj[m] = slurp(dir_ / std::to_string(m) / "trajectory.csv");
    paths[m] = read_paths<2>((dir_ / std::to_string(m) / "paths.csv").string());
  }
  EXPECT_EQ(traj[0], traj[1]);
  ASSERT_EQ(paths[0].size(), paths[1].size());
  int earlier = 0;
  for (std::size_t s = 0; s < paths[0].size(); ++s) {
    ASSERT_EQ(paths[0][s].moves.size(), paths[1][s].moves.size());
    double end_seq = 0, end_con = 0;
    for (std::size_t k = 0; k < paths[0][s].moves.size(); ++k) {
      const Move<2>& a = paths[0][s].moves[k];
      const Move<2>& b = paths[1][s].moves[k];
      EXPECT_EQ(a.robot, b.robot);
      EXPECT_EQ(a.from, b.from);
      EXPECT_EQ(a.to, b.to);
      EXPECT_LE(b.t_start, a.t_start);
      earlier += b.t_start < a.t_start;
      end_seq = std::max(end_seq, a.t_end);
      end_con = std::max(end_con, b.t_end);
    }
    EXPECT_LE(end_con, end_seq);
  }
  EXPECT_GT(earlier, 100);  // the robots of a push do move together
  EXPECT_LT(makespan[1], makespan[0] / 5);
}

TEST_F(LocalPlanners, DecentralizedResolvesAutoPushesToOne) {
  // Until the agents plan several pushes per epoch, `auto` means 1 there, and the resolved
  // scenario says so; an explicit larger count is lowered with a warning.
  for (const char* keys : {"pushes: auto", "pushes: 4"}) {
    Scenario s = default_mission(keys);
    s.mode = PlannerMode::Decentralized;
    s.max_steps = 2;
    SessionOptions o;
    o.out = (dir_ / "dec").string();
    std::vector<std::string> warnings;
    o.on_warning = [&](const std::string& w) { warnings.push_back(w); };
    Session session = open_session(s, o);
    EXPECT_EQ(session.scenario().planner.pushes, 1) << keys;
    const std::string yaml = slurp(dir_ / "dec" / "scenario.resolved.yaml");
    EXPECT_NE(yaml.find("\n  pushes: 1\n"), std::string::npos) << yaml;
    EXPECT_EQ(warnings.size(), std::string(keys) == "pushes: 4" ? 1u : 0u) << keys;
    session.run();
  }
  Session central = open_session(default_mission("pushes: auto"), SessionOptions{});
  EXPECT_EQ(central.scenario().planner.pushes, 0);
}

TEST_F(LocalPlanners, SessionEqualsRipsnavRun) {
#ifndef RIPSNAV_HAVE_BINARY
  GTEST_SKIP() << "needs the ripsnav executable (the sanitizer pass builds libraries and unit tests only)";
#endif
  for (const char* mode : {"centralized", "decentralized"}) {
    SCOPED_TRACE(mode);
    const fs::path cli = dir_ / (std::string("cli-") + mode), api = dir_ / (std::string("api-") + mode);
    const CliResult r = run_cli(dir_, {"run", (dir_ / "s.yaml").string(), "--mode", mode, "--quiet",
                                       "--out", cli.string(), "--loss", "0.05"});
    ASSERT_EQ(r.exit_code, 0) << r.err;

    Scenario s = load_scenario((dir_ / "s.yaml").string());
    s.mode = std::string(mode) == "decentralized" ? PlannerMode::Decentralized : PlannerMode::Centralized;
    SessionOptions o;
    o.out = api.string();
    NetworkOptions net;
    net.loss = 0.05;
    Session session = open_session(s, o, net);
    EXPECT_EQ(session.dim(), 2);
    EXPECT_EQ(session.robots(), 12);
    int recorded = 0;
    while (!session.done()) {
      const StepResult& st = session.step();
      if (!st.recorded) continue;
      ++recorded;
      EXPECT_EQ(st.step, session.step_count());
      EXPECT_EQ(st.move_from.size(), 2 * st.move_robot.size());
      // The session's positions are where the step's moves ended.
      for (std::size_t k = 0; k < st.move_robot.size(); ++k)
        for (int d = 0; d < 2; ++d)
          EXPECT_EQ(session.positions()[static_cast<std::size_t>(st.move_robot[k]) * 2 + d], st.move_to[2 * k + d]);
    }
    const MissionSummary& sum = session.finish();
    EXPECT_EQ(recorded, sum.steps);
    EXPECT_EQ(session.robots(), 14);  // the failed one stays by id, two inserted
    EXPECT_EQ(static_cast<int>(session.positions().size()), 14 * 2);
    EXPECT_EQ(&session.finish(), &sum);  // once
    for (const char* f : {"trajectory.csv", "paths.csv", "events.jsonl"})
      EXPECT_EQ(slurp(cli / f), slurp(api / f)) << f;
    EXPECT_EQ(untimed_steps(cli / "steps.csv"), untimed_steps(api / "steps.csv"));
    // The last trajectory row is the session's final configuration.
    const auto traj = read_trajectory<2>((api / "trajectory.csv").string());
    ASSERT_FALSE(traj.empty());
    const auto& last = traj.back().positions;
    ASSERT_EQ(last.size() * 2, session.positions().size());
    for (std::size_t i = 0; i < last.size(); ++i)
      for (int d = 0; d < 2; ++d) EXPECT_EQ(last[i][d], session.positions()[2 * i + d]);
  }
}

TEST_F(LocalPlanners, RunStopsWhenTheCallbackSaysSoAndWritesNoFolderWithoutOut) {
  const Scenario s = load_scenario((dir_ / "s.yaml").string());
  Session session = open_session(s, SessionOptions{});
  int seen = 0;
  const MissionSummary& sum = session.run(-1, [&](const StepResult& r) {
    EXPECT_TRUE(r.recorded);
    return ++seen < 4;
  });
  EXPECT_EQ(seen, 4);
  EXPECT_EQ(sum.steps, 4);
  EXPECT_EQ(sum.status, MissionStatus::Interrupted);
  EXPECT_EQ(session.dir(), "");
  EXPECT_TRUE(session.done());
  EXPECT_FALSE(session.step().recorded);  // nothing runs after finish()
  EXPECT_EQ(session.step_count(), 4);
}

TEST_F(LocalPlanners, BadNetworkOptionIsAnInputError) {
  Scenario s = load_scenario((dir_ / "s.yaml").string());
  s.mode = PlannerMode::Decentralized;
  NetworkOptions net;
  net.latency = "uniform:2:1";
  EXPECT_THROW(local_planners(s, net), InputError);
  net = {};
  net.consensus = "vote";
  EXPECT_THROW(local_planners(s, net), InputError);
  s.mode = PlannerMode::Centralized;
  EXPECT_NO_THROW(local_planners(s, net));  // no network in centralized mode
}

}  // namespace
}  // namespace ripsnav::test
