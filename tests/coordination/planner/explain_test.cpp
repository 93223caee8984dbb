// explain_step re-plans a recorded step: the chosen tail and the moves it prints are the ones the
// run folder recorded for that step.
#include "coordination/planner/explain.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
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

}  // namespace
}  // namespace ripsnav
