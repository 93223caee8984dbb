// `ripsnav check DIR` on hand-written run folders: a clean run exits 0 with the summary line, a
// corrupted position exits 1 naming the step, kind and robots, and missing or malformed inputs
// exit 2 with one "FILE[:LINE]: ..." line on stderr.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "cli_runner.hpp"

namespace {

namespace fs = std::filesystem;
using ripsnav::test::slurp;

struct CliRun {
  int code = -1;
  std::string out, err;
};

class CheckCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = ripsnav::test::scratch_dir("ripsnav_check_cli");
    fs::create_directories(dir_ / "run");
    write_clean_run();
  }
  void TearDown() override { fs::remove_all(dir_); }

  void write(const std::string& name, const std::string& text) {
    std::ofstream(dir_ / "run" / name, std::ios::binary) << text;
  }

  static constexpr const char* kPathsHeader =
      "step,push,order,robot,from_x,from_y,to_x,to_y,t_start,t_end\n";

  // Three robots in a line, R = 10, r = 1, max_speed 1, a wall far away. Step 1 pushes the line
  // right head first, one robot after the other; step 2 moves nobody; step 3 moves robot 0 up
  // by 2.
  void write_clean_run() {
    write("world.json",
          R"({"schema":1,"dim":2,"bounds":{"min":[-10,-10],"max":[40,20]},)"
          R"("obstacles":[{"polygon":[[30,-10],[32,-10],[32,20],[30,20]]}],"source":"hand"})");
    write("summary.json",
          R"({"status":"max_steps","radius":10.0,"robot_radius":1.0,"max_speed":1.0})");
    write("trajectory.csv",
          "step,robot,x,y,state\n"
          "0,0,0,0,active\n0,1,4,0,active\n0,2,8,0,active\n"
          "1,0,4,0,active\n1,1,8,0,active\n1,2,12,0,active\n"
          "2,0,4,0,active\n2,1,8,0,active\n2,2,12,0,active\n"
          "3,0,4,2,active\n3,1,8,0,active\n3,2,12,0,active\n");
    write("paths.csv", std::string(kPathsHeader) +
                           "1,0,0,2,8,0,12,0,0,4\n1,0,1,1,4,0,8,0,4,8\n1,0,2,0,0,0,4,0,8,12\n"
                           "3,0,0,0,4,0,4,2,0,2\n");
  }

  CliRun check(const std::vector<std::string>& extra = {}) {
    std::vector<std::string> args = {"check", (dir_ / "run").string()};
    args.insert(args.end(), extra.begin(), extra.end());
    const ripsnav::test::CliResult r = ripsnav::test::run_cli(dir_, args);
    return {r.exit_code, r.out, r.err};
  }

  std::string run_path(const std::string& name) const { return (dir_ / "run" / name).string(); }

  fs::path dir_;
};

TEST_F(CheckCli, CleanRunExitsZero) {
  const CliRun r = check();
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.out, "clean: 3 steps, 3 robots\n");
  EXPECT_EQ(r.err, "");
}

TEST_F(CheckCli, CorruptedPositionIsCaughtAtItsStep) {
  // Robot 1 of step 2 moved onto robot 0 in trajectory.csv only.
  std::string t = slurp(dir_ / "run" / "trajectory.csv");
  const std::string row = "2,1,8,0,active\n";
  t.replace(t.find(row), row.size(), "2,1,5,0,active\n");
  write("trajectory.csv", t);
  const CliRun r = check();
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_EQ(r.out.rfind("violation at step 2: Collision (robots 0, 1): ", 0), 0u) << r.out;
  EXPECT_EQ(r.err, "");
}

TEST_F(CheckCli, TeleportIsAMoveMismatch) {
  std::string t = slurp(dir_ / "run" / "trajectory.csv");
  const std::string row = "2,2,12,0,active\n";
  t.replace(t.find(row), row.size(), "2,2,13,0,active\n");
  write("trajectory.csv", t);
  const CliRun r = check();
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_EQ(r.out.rfind("violation at step 2: MoveMismatch (robots 2): ", 0), 0u) << r.out;
}

TEST_F(CheckCli, WrongPushOrderIsASweptCollision) {
  // Tail first: robot 0 arrives at (4, 0) at t = 4 while robot 1 still stands there.
  write("paths.csv", std::string(kPathsHeader) +
                         "1,0,0,0,0,0,4,0,0,4\n1,0,1,1,4,0,8,0,4,8\n1,0,2,2,8,0,12,0,8,12\n"
                         "3,0,0,0,4,0,4,2,0,2\n");
  const CliRun r = check();
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_EQ(r.out.rfind("violation at step 1: SweptCollision (robots 0, 1): ", 0), 0u) << r.out;
  EXPECT_NE(r.out.find("at t = 4 s"), std::string::npos) << r.out;
}

TEST_F(CheckCli, TimedScheduleIsCheckedInContinuousTime) {
  // The whole line moves at once, 4 apart at every instant: clean.
  write("paths.csv", std::string(kPathsHeader) +
                         "1,0,0,2,8,0,12,0,0,4\n1,0,1,1,4,0,8,0,0,4\n1,0,2,0,0,0,4,0,0,4\n"
                         "3,0,0,0,4,0,4,2,0,2\n");
  CliRun r = check();
  EXPECT_EQ(r.code, 0) << r.out << r.err;
  EXPECT_EQ(r.out, "clean: 3 steps, 3 robots\n");
  // Robot 0 over 2 units in 1.5 s at max_speed 1.
  write("paths.csv", std::string(kPathsHeader) +
                         "1,0,0,2,8,0,12,0,0,4\n1,0,1,1,4,0,8,0,0,4\n1,0,2,0,0,0,4,0,0,4\n"
                         "3,0,0,0,4,0,4,2,0,1.5\n");
  r = check();
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_EQ(r.out.rfind("violation at step 3: SpeedExceeded (robots 0): ", 0), 0u) << r.out;
}

TEST_F(CheckCli, FailedRobotNeedsPerComponentToSplit) {
  // Robot 1 fails at step 2 and a far robot 0 then relies on it as a relay.
  write("trajectory.csv",
        "step,robot,x,y,state\n"
        "0,0,0,0,active\n0,1,9,0,active\n0,2,18,0,active\n"
        "1,0,0,0,active\n1,1,9,0,failed\n1,2,18,0,active\n");
  write("paths.csv", kPathsHeader);
  const CliRun whole = check();
  EXPECT_EQ(whole.code, 1) << whole.err;
  EXPECT_EQ(whole.out.rfind("violation at step 1: CommDisconnected (robots 0, 2): ", 0), 0u)
      << whole.out;
  const CliRun split = check({"--per-component"});
  EXPECT_EQ(split.code, 0) << split.err;
  EXPECT_EQ(split.out, "clean: 1 steps, 3 robots\n");
}

TEST_F(CheckCli, MissingFilesExitTwo) {
  for (const char* name : {"summary.json", "world.json", "trajectory.csv", "paths.csv"}) {
    SetUp();
    fs::remove(dir_ / "run" / name);
    const CliRun r = check();
    EXPECT_EQ(r.code, 2) << name;
    EXPECT_EQ(r.out, "") << name;
    EXPECT_EQ(r.err.rfind(run_path(name) + ": ", 0), 0u) << r.err;
    EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << "one line: " << r.err;
  }
}

TEST_F(CheckCli, MalformedInputsExitTwo) {
  write("summary.json", R"({"radius":10.0})");
  CliRun r = check();
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err,
            run_path("summary.json") + ": missing key 'robot_radius' (the robot radius r)\n");

  write("summary.json", R"({"radius":-1,"robot_radius":1,"max_speed":1})");
  r = check();
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err,
            run_path("summary.json") + ": expected a finite number > 0 for 'radius', got -1\n");

  write("summary.json", R"({"radius":10,"robot_radius":1})");
  r = check();
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err, run_path("summary.json") +
                       ": missing key 'max_speed' (the robots' speed bound)\n");

  write("summary.json", "{\n\"radius\": 10,\n oops }");
  r = check();
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err, run_path("summary.json") + ":3: expected valid JSON\n");

  write_clean_run();
  write("paths.csv", std::string(kPathsHeader) + "1,0,0,7,8,0,12,0,0,4\n");
  r = check();
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err.rfind(run_path("paths.csv") + ":2: expected a robot id < 3", 0), 0u) << r.err;

  write_clean_run();
  write("paths.csv", slurp(dir_ / "run" / "paths.csv") + "9,0,0,0,4,2,4,3,0,1\n");
  r = check();
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err.rfind(run_path("paths.csv") + ":6: expected no moves after step 3", 0), 0u)
      << r.err;

  write_clean_run();
  write("trajectory.csv", "step,robot,x,y,z,state\n0,0,0,0,0,active\n");
  r = check();
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(
      r.err.rfind(run_path("trajectory.csv") + ":1: expected header 'step,robot,x,y,state'", 0), 0u)
      << r.err;
}

}  // namespace
