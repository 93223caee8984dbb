// check_run_folder: a run folder written by a Session checks clean; a tampered trajectory is
// caught with the step and kind; a malformed file is an InputError naming it.
#include "coordination/mission/check_run.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "coordination/mission/session.hpp"
#include "coordination/planner/planner.hpp"
#include "maps/input_error.hpp"

namespace ripsnav {
namespace {

namespace fs = std::filesystem;

PlannerSource centralized() {
  PlannerSource src;
  src.make2 = [](const PlannerDef& p, const RobotDef& r, Environment<2>& e) -> std::unique_ptr<StepPlanner<2>> {
    return std::make_unique<Planner<2>>(p, r, e);
  };
  src.make3 = [](const PlannerDef& p, const RobotDef& r, Environment<3>& e) -> std::unique_ptr<StepPlanner<3>> {
    return std::make_unique<Planner<3>>(p, r, e);
  };
  return src;
}

fs::path run_folder(const std::string& name, int steps) {
  const fs::path dir = fs::temp_directory_path() / ("ripsnav_check_run_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  const Scenario s = parse_scenario(
      "dim: 2\nmap: {builtin: thesis-free, seed: 1}\nrobots: {count: 10, seed: 2}\nmax_steps: " +
          std::to_string(steps) + "\n",
      "check_run");
  SessionOptions o;
  o.out = dir.string();
  Session session(s, o, centralized());
  session.run();
  return dir;
}

TEST(CheckRun, SessionFolderIsClean) {
  const fs::path dir = run_folder("clean", 15);
  const RunCheck res = check_run_folder(dir.string());
  EXPECT_TRUE(res.clean) << res.line;
  EXPECT_EQ(res.steps, 15);
  EXPECT_EQ(res.robots, 10);
  EXPECT_EQ(res.line, "clean: 15 steps, 10 robots\n");
  fs::remove_all(dir);
}

TEST(CheckRun, TeleportedRobotIsCaughtAtItsStep) {
  const fs::path dir = run_folder("teleport", 6);
  // Move robot 0 of step 4 far away: its recorded moves no longer lead there.
  std::ifstream in(dir / "trajectory.csv");
  std::stringstream out;
  std::string line;
  std::getline(in, line);
  out << line << "\n";
  while (std::getline(in, line)) {
    if (line.rfind("4,0,", 0) == 0) {
      std::stringstream ls(line);
      std::string step, id, x;
      std::getline(ls, step, ',');
      std::getline(ls, id, ',');
      std::getline(ls, x, ',');
      std::string rest;
      std::getline(ls, rest);
      line = step + "," + id + "," + std::to_string(std::stod(x) + 500.0) + "," + rest;
    }
    out << line << "\n";
  }
  in.close();
  std::ofstream(dir / "trajectory.csv") << out.str();
  const RunCheck res = check_run_folder(dir.string());
  EXPECT_FALSE(res.clean);
  EXPECT_EQ(res.violation.step, 4);
  EXPECT_EQ(res.line.rfind("violation at step 4: ", 0), 0u) << res.line;
  fs::remove_all(dir);
}

TEST(CheckRun, MissingSummaryIsAnInputErrorNamingIt) {
  const fs::path dir = run_folder("nosummary", 2);
  fs::remove(dir / "summary.json");
  try {
    check_run_folder(dir.string());
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("summary.json"), std::string::npos) << e.what();
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace ripsnav
