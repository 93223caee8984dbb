// explain_step re-plans a recorded step: the chosen tail and the moves it prints are the ones the
// run folder recorded for that step.
#include "coordination/planner/explain.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "coordination/mission/run_folder.hpp"
#include "coordination/mission/run_io.hpp"
#include "coordination/mission/session.hpp"
#include "coordination/planner/planner.hpp"
#include "maps/input_error.hpp"

namespace ripsnav {
namespace {

namespace fs = std::filesystem;

TEST(Explain, ReplansTheRecordedStep) {
  const fs::path dir = fs::temp_directory_path() / ("ripsnav_explain_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  const Scenario s = parse_scenario(
      "dim: 2\nmap: {builtin: thesis-sparse, seed: 1}\nrobots: {count: 12, seed: 3}\nmax_steps: 8\n",
      "explain");
  PlannerSource src;
  src.make2 = [](const PlannerDef& p, const RobotDef& r, Environment<2>& e) -> std::unique_ptr<StepPlanner<2>> {
    return std::make_unique<Planner<2>>(p, r, e);
  };
  SessionOptions o;
  o.out = dir.string();
  Session session(s, o, src);
  std::vector<StepResult> steps;
  session.run(-1, [&](const StepResult& r) {
    steps.push_back(r);
    return true;
  });
  ASSERT_EQ(steps.size(), 8u);
  for (const int k : {1, 5, 8}) {
    const StepResult& r = steps[static_cast<std::size_t>(k - 1)];
    const std::string text = explain_step(dir.string(), k, 5);
    EXPECT_EQ(text.rfind("step " + std::to_string(k) + ": planned on the positions after step " +
                             std::to_string(k - 1) + ", 12 robots",
                         0),
              0u)
        << text;
    EXPECT_NE(text.find(", tail " + std::to_string(r.tail)), std::string::npos) << text;
    ASSERT_FALSE(r.move_robot.empty());
    // The head moves first: its line is the first under "moves in execution order".
    const std::string head = "moves in execution order, with their schedule (seconds from the step's start):\n";
    const std::size_t at = text.find(head + "  robot ");
    ASSERT_NE(at, std::string::npos) << text;
    EXPECT_EQ(text.find("  robot " + std::to_string(r.move_robot.front()) + " ", at), at + head.size())
        << text;
    // Every move with the times the mission gave it, in order.
    std::size_t from = at;
    for (std::size_t m = 0; m < r.move_robot.size(); ++m) {
      const std::string times = "  [" + fmt_double(r.move_t_start[m]) + ", " + fmt_double(r.move_t_end[m]) + "]\n";
      from = text.find(times, from);
      ASSERT_NE(from, std::string::npos) << "move " << m << "\n" << text;
    }
    EXPECT_NE(text.find("schedule length " + fmt_double(r.stats.duration_s) + " s\n"), std::string::npos)
        << text;
  }
  EXPECT_THROW(explain_step(dir.string(), 0), InputError);
  EXPECT_THROW(explain_step(dir.string(), 10), InputError);
  fs::remove_all(dir);
}

// A robot whose only sight line to the team passes 0.5 from a box (r = 1): sight is clear, the
// capsule is not, so it is a motion-clear component of its own and explain names the line and
// the place where it grazes the box.
TEST(Explain, NamesTheGrazingLineOfAStrandedRobot) {
  const fs::path dir = fs::temp_directory_path() / ("ripsnav_explain_strand_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::ofstream(dir / "world.json")
      << R"({"schema": 1, "dim": 2, "bounds": {"min": [-10, -10], "max": [80, 10]},
             "obstacles": [{"polygon": [[14, 0.5], [16, 0.5], [16, 2], [14, 2]]}]})";
  std::ofstream(dir / "team.csv") << "x,y\n0,0\n6,0\n12,0\n18,0\n";
  const Scenario s = parse_scenario(
      "dim: 2\nmap: {file: " + (dir / "world.json").string() +
          "}\nradius: 10\ndelta: 1.5\nrobots: {positions: " + (dir / "team.csv").string() + ", radius: 1}\n"
          "goal: {position: [70, 0], radius: 3}\nheuristic: euclidean\nmax_steps: 1\n",
      "explain");
  PlannerSource src;
  src.make2 = [](const PlannerDef& p, const RobotDef& r, Environment<2>& e) -> std::unique_ptr<StepPlanner<2>> {
    return std::make_unique<Planner<2>>(p, r, e);
  };
  SessionOptions o;
  o.out = (dir / "run").string();
  Session session(s, o, src);
  session.run(-1, [](const StepResult&) { return true; });
  const std::string text = explain_step((dir / "run").string(), 1, 5);
  EXPECT_NE(text.find("motion-clear components 2"), std::string::npos) << text;
  EXPECT_NE(text.find("stranded: robot 3 is reachable only along the line 3-2, which grazes an obstacle at ("),
            std::string::npos)
      << text;
  EXPECT_NE(text.find("(clearance 0.5 < r = 1)\n"), std::string::npos) << text;
  // The team's own robots are not listed as stranded.
  EXPECT_EQ(text.find("stranded: robots"), std::string::npos) << text;
  fs::remove_all(dir);
}

}  // namespace
}  // namespace ripsnav
