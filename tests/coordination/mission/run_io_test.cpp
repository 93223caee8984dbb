// trajectory.csv / paths.csv: bit-identical round trips in 2D and 3D, flush per step (a reader
// sees every finished step while the writer is still open), tolerated input variants, and the
// exact "FILE:LINE[:COL]: ..." message of every malformed-input case.
#include "coordination/mission/run_io.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>
#include <vector>

#include "maps/input_error.hpp"

namespace ripsnav {
namespace {

namespace fs = std::filesystem;

class RunIo : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("ripsnav_run_io_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  std::string write(const std::string& name, const std::string& text) const {
    std::ofstream(path(name), std::ios::binary) << text;
    return path(name);
  }
  static std::string slurp(const std::string& p) {
    std::ifstream in(p, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
  }
  fs::path dir_;
};

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

// Runs f, expects an InputError and returns its what().
template <class F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no InputError";
  return "";
}

const std::vector<double> kAwkward = {
    0.1, -0.0, 1.0 / 3.0, 5e-324, -1e12, 123456789.123456789, std::nextafter(1.0, 2.0)};

TEST_F(RunIo, TrajectoryRoundTrip2D) {
  std::vector<Vec2> p0, p1;
  for (std::size_t i = 0; i < kAwkward.size(); ++i) {
    p0.push_back(Vec2(kAwkward[i], kAwkward[kAwkward.size() - 1 - i]));
    p1.push_back(Vec2(kAwkward[i] * 0.5, 7.25));
  }
  std::vector<RobotState> s0(p0.size(), RobotState::Active), s1 = s0;
  s1[2] = RobotState::Failed;
  {
    TrajectoryWriter<2> w(path("t.csv"));
    w.write_step(0, p0, s0);
    w.write_step(1, p1, s1);
  }
  const auto steps = read_trajectory<2>(path("t.csv"));
  ASSERT_EQ(steps.size(), 2u);
  const std::vector<Vec2>* want[] = {&p0, &p1};
  for (int s = 0; s < 2; ++s) {
    EXPECT_EQ(steps[s].step, s);
    ASSERT_EQ(steps[s].positions.size(), p0.size());
    for (std::size_t i = 0; i < p0.size(); ++i)
      for (int k = 0; k < 2; ++k)
        EXPECT_TRUE(same_bits(steps[s].positions[i][k], (*want[s])[i][k])) << s << " " << i;
  }
  EXPECT_EQ(steps[0].state, s0);
  EXPECT_EQ(steps[1].state, s1);
  EXPECT_EQ(steps[0].line, 2);
  EXPECT_EQ(steps[1].line, 2 + static_cast<int>(p0.size()));
  const std::string text = slurp(path("t.csv"));
  EXPECT_EQ(text.substr(0, text.find('\n')), "step,robot,x,y,state");
  EXPECT_NE(text.find("\n0,0,0.10000000000000001,"), std::string::npos) << text;
  EXPECT_NE(text.find("\n1,2,0.16666666666666666,7.25,failed\n"), std::string::npos) << text;
  EXPECT_EQ(run_csv_dimension(path("t.csv")), 2);
}

TEST_F(RunIo, TrajectoryRoundTrip3D) {
  const std::vector<Vec3> p{{0.1, 0.2, 0.3}, {-1.0 / 3, 1e-300, 2}};
  const std::vector<RobotState> s{RobotState::Failed, RobotState::Active};
  {
    TrajectoryWriter<3> w(path("t.csv"));
    w.write_step(0, p, s);
  }
  EXPECT_EQ(slurp(path("t.csv")),
            "step,robot,x,y,z,state\n"
            "0,0,0.10000000000000001,0.20000000000000001,0.29999999999999999,failed\n"
            "0,1,-0.33333333333333331,1e-300,2,active\n");
  const auto steps = read_trajectory<3>(path("t.csv"));
  ASSERT_EQ(steps.size(), 1u);
  for (int i = 0; i < 2; ++i)
    for (int k = 0; k < 3; ++k) EXPECT_TRUE(same_bits(steps[0].positions[i][k], p[i][k]));
  EXPECT_EQ(steps[0].state, s);
  EXPECT_EQ(run_csv_dimension(path("t.csv")), 3);
}

TEST_F(RunIo, WritersFlushEveryStep) {
  const std::vector<Vec2> p{{1, 2}, {3, 4}};
  const std::vector<RobotState> s(2, RobotState::Active);
  TrajectoryWriter<2> tw(path("t.csv"));
  PathsWriter<2> pw(path("p.csv"));
  tw.write_step(0, p, s);
  tw.write_step(1, p, s);
  const std::vector<Move<2>> moves{{1, {3, 4}, {5, 6}}};
  pw.write_step(1, moves);
  // Still open: everything written so far must already be on disk.
  EXPECT_EQ(read_trajectory<2>(path("t.csv")).size(), 2u);
  const auto pm = read_paths<2>(path("p.csv"));
  ASSERT_EQ(pm.size(), 1u);
  EXPECT_EQ(pm[0].moves[0].to, Vec2(5, 6));
}

TEST_F(RunIo, PathsRoundTrip) {
  {
    PathsWriter<2> w(path("p.csv"));
    // Two pushes in step 1: push 0 has two moves, push 1 one (its order restarts at 0).
    const std::vector<Move<2>> s1{{2, {0.1, 0}, {1, 1}, 0, 0, 1.5},
                                  {0, {5, 5}, {0.1, 0}, 0, 1.5, 0.1},
                                  {4, {7, 7}, {8, 8}, 1, 0.25, 2}};
    const std::vector<Move<2>> s3{{1, {-0.0, 2}, {3, 1.0 / 3}}};
    w.write_step(1, s1);
    w.write_step(2, {});  // no moves: no rows
    w.write_step(3, s3);
  }
  EXPECT_EQ(slurp(path("p.csv")),
            "step,push,order,robot,from_x,from_y,to_x,to_y,t_start,t_end\n"
            "1,0,0,2,0.10000000000000001,0,1,1,0,1.5\n"
            "1,0,1,0,5,5,0.10000000000000001,0,1.5,0.10000000000000001\n"
            "1,1,0,4,7,7,8,8,0.25,2\n"
            "3,0,0,1,-0,2,3,0.33333333333333331,0,0\n");
  const auto steps = read_paths<2>(path("p.csv"));
  ASSERT_EQ(steps.size(), 2u);
  EXPECT_EQ(steps[0].step, 1);
  ASSERT_EQ(steps[0].moves.size(), 3u);
  EXPECT_EQ(steps[0].moves[1].robot, 0);
  EXPECT_EQ(steps[0].moves[1].from, Vec2(5, 5));
  EXPECT_EQ(steps[0].moves[1].t_start, 1.5);
  EXPECT_TRUE(same_bits(steps[0].moves[1].t_end, 0.1));  // the reader does not judge times
  EXPECT_EQ(steps[0].moves[2].push, 1);
  EXPECT_EQ(steps[0].moves[2].t_start, 0.25);
  EXPECT_EQ(steps[0].lines, (std::vector<int>{2, 3, 4}));
  EXPECT_EQ(steps[1].step, 3);
  EXPECT_TRUE(std::signbit(steps[1].moves[0].from[0]));
  EXPECT_TRUE(same_bits(steps[1].moves[0].to[1], 1.0 / 3));
  EXPECT_EQ(run_csv_dimension(path("p.csv")), 2);

  {
    PathsWriter<3> w(path("p3.csv"));
    const std::vector<Move<3>> m{{0, {1, 2, 3}, {4, 5, 6}}};
    w.write_step(4, m);
  }
  EXPECT_EQ(slurp(path("p3.csv")),
            "step,push,order,robot,from_x,from_y,from_z,to_x,to_y,to_z,t_start,t_end\n"
            "4,0,0,0,1,2,3,4,5,6,0,0\n");
  const auto s3 = read_paths<3>(path("p3.csv"));
  ASSERT_EQ(s3.size(), 1u);
  EXPECT_EQ(s3[0].moves[0].to, Vec3(4, 5, 6));
  EXPECT_EQ(run_csv_dimension(path("p3.csv")), 3);
}

TEST_F(RunIo, ToleratesBomCrlfBlankLinesAndSpaces) {
  const auto p = write("t.csv",
                       "\xEF\xBB\xBFstep, robot ,x,y,state\r\n"
                       "\r\n"
                       "0,0, 1.5 ,2,active\r\n"
                       "  \t\n"
                       "0,1,3,4,\tfailed\r\n"
                       "1,0,1.5,2,active\n"
                       "1,1,3,4,failed");  // no final newline
  const auto steps = read_trajectory<2>(p);
  ASSERT_EQ(steps.size(), 2u);
  EXPECT_EQ(steps[0].positions[0], Vec2(1.5, 2));
  EXPECT_EQ(steps[0].state[1], RobotState::Failed);
  EXPECT_EQ(steps[1].line, 6);
}

TEST_F(RunIo, HeaderOnlyPathsIsEmpty) {
  const auto p = write("p.csv", "step,push,order,robot,from_x,from_y,to_x,to_y,t_start,t_end\n");
  EXPECT_TRUE(read_paths<2>(p).empty());
}

TEST_F(RunIo, MalformedTrajectoryMessages) {
  const std::string h = "step,robot,x,y,state\n";
  struct Case {
    std::string text;
    std::string message;  // after "FILE"
  };
  const std::vector<Case> cases = {
      {"", ": empty file, expected header 'step,robot,x,y,state'"},
      {"step,robot,x,y,z,state\n",
       ":1: expected header 'step,robot,x,y,state' (2D), got 'step,robot,x,y,z,state'"},
      {h, ": expected at least one step, got none"},
      {h + "0,0,1,2\n", ":2: expected 5 fields (step,robot,x,y,state), got 4"},
      {h + "0,0,abc,2,active\n", ":2:5: expected a number for x, got 'abc'"},
      {h + "0,0,1,nan,active\n", ":2:7: expected a finite number for y, got 'nan'"},
      {h + "0,0,1,2e13,active\n", ":2:7: expected a number within 1e12 for y, got '2e13'"},
      {h + "x,0,1,2,active\n", ":2:1: expected a non-negative integer for step, got 'x'"},
      {h + "0,-1,1,2,active\n", ":2:3: expected a non-negative integer for robot, got '-1'"},
      {h + "0,0,1,2,dead\n", ":2:9: expected state 'active' or 'failed', got 'dead'"},
      {h + "1,0,1,2,active\n", ":2: expected step 0, got step 1"},
      {h + "0,1,1,2,active\n", ":2: expected robot 0, got robot 1"},
      {h + "0,0,1,2,active\n0,0,1,2,active\n", ":3: expected robot 1, got robot 0"},
      {h + "0,0,1,2,active\n0,1,1,2,active\n2,0,1,2,active\n", ":4: expected step 1, got step 2"},
      {h + "0,0,1,2,active\n0,1,1,2,active\n1,0,1,2,active\n",
       ":4: step 1 ends after 1 robots, expected at least 2 (robots never leave a trajectory)"},
  };
  for (const auto& c : cases) {
    const auto p = write("bad.csv", c.text);
    EXPECT_EQ(error_of([&] { read_trajectory<2>(p); }), p + c.message) << c.text;
  }
  EXPECT_EQ(error_of([&] { read_trajectory<2>(path("missing.csv")); }),
            path("missing.csv") + ": cannot open file");
}

// Inserted robots are appended from their step on; failed ones stay with state failed.
TEST_F(RunIo, TrajectoryGrowsWhenRobotsJoin) {
  {
    TrajectoryWriter<2> w(path("t.csv"));
    const std::vector<Vec2> p0{Vec2(0, 0), Vec2(1, 0)}, p1{Vec2(0, 0), Vec2(1, 0), Vec2(2, 0)};
    w.write_step(0, p0, std::vector<RobotState>(2, RobotState::Active));
    w.write_step(
        1, p1, std::vector<RobotState>{RobotState::Failed, RobotState::Active, RobotState::Active});
  }
  TrajectoryReader<2> r(path("t.csv"));
  TrajectoryStep<2> s;
  ASSERT_TRUE(r.next(s));
  EXPECT_EQ(r.num_robots(), 2);
  ASSERT_TRUE(r.next(s));
  EXPECT_EQ(r.num_robots(), 3);
  EXPECT_EQ(s.positions[2], Vec2(2, 0));
  EXPECT_EQ(s.state[0], RobotState::Failed);
  EXPECT_FALSE(r.next(s));
}

TEST_F(RunIo, StreamingReaderStopsAtTheBadStep) {
  const auto p = write("t.csv",
                       "step,robot,x,y,z,state\n0,0,1,2,3,active\n1,0,1,2,3,active\n"
                       "2,0,1,2,oops,active\n");
  TrajectoryReader<3> r(p);
  TrajectoryStep<3> s;
  ASSERT_TRUE(r.next(s));
  EXPECT_EQ(r.num_robots(), 1);
  // Step 1 is complete only once the next row is seen; that row is bad.
  EXPECT_EQ(error_of([&] { r.next(s); }), p + ":4:9: expected a number for z, got 'oops'");
}

TEST_F(RunIo, MalformedPathsMessages) {
  const std::string cols = "step,push,order,robot,from_x,from_y,to_x,to_y,t_start,t_end";
  const std::string h = cols + "\n";
  struct Case {
    std::string text;
    std::string message;
  };
  const std::vector<Case> cases = {
      {"step,robot,x,y,state\n",
       ":1: expected header '" + cols + "' (2D), got 'step,robot,x,y,state'"},
      {"step,order,robot,from_x,from_y,to_x,to_y\n",  // the format before timed schedules
       ":1: expected header '" + cols + "' (2D), got 'step,order,robot,from_x,from_y,to_x,to_y'"},
      {h + "0,0,0,0,1,2,3,4,0,1\n",
       ":2:1: expected step >= 1 (moves of step s lead from step s-1 to s), got 0"},
      {h + "1,0,1,0,1,2,3,4,0,1\n", ":2: expected push 0 order 0, got push 0 order 1"},
      {h + "1,1,0,0,1,2,3,4,0,1\n", ":2: expected push 0 order 0, got push 1 order 0"},
      {h + "1,0,0,0,1,2,3,4,0,1\n1,0,2,0,1,2,3,4,0,1\n",
       ":3: expected push 0 order 1 (or push 1 order 0), got push 0 order 2"},
      {h + "1,0,0,0,1,2,3,4,0,1\n1,2,0,0,1,2,3,4,0,1\n",
       ":3: expected push 0 order 1 (or push 1 order 0), got push 2 order 0"},
      {h + "1,0,0,0,1,2,3,4,0,1\n1,1,1,0,1,2,3,4,0,1\n",
       ":3: expected push 1 order 0, got push 1 order 1"},
      {h + "2,0,0,0,1,2,3,4,0,1\n1,0,0,0,1,2,3,4,0,1\n",
       ":3: expected step > 2 (steps ascend, each step's rows together), got step 1"},
      {h + "1,0,0,0,1,2,3,4,0\n", ":2: expected 10 fields (" + cols + "), got 9"},
      {h + "1,0,0,0,1,2,3,inf,0,1\n", ":2:15: expected a finite number for to_y, got 'inf'"},
      {h + "1,0,0,0,1,2,3,4,0,nan\n", ":2:19: expected a finite number for t_end, got 'nan'"},
  };
  for (const auto& c : cases) {
    const auto p = write("bad.csv", c.text);
    EXPECT_EQ(error_of([&] { read_paths<2>(p); }), p + c.message) << c.text;
  }
}

TEST_F(RunIo, DimensionOfUnknownHeader) {
  const auto p = write("x.csv", "a,b\n");
  EXPECT_NE(error_of([&] { run_csv_dimension(p); }).find(p + ":1: expected header"),
            std::string::npos);
}

TEST_F(RunIo, UnwritablePathIsAnInputError) {
  const std::string p = path("no/such/dir/t.csv");
  EXPECT_EQ(error_of([&] { TrajectoryWriter<2> w(p); }), p + ": cannot create file");
}

}  // namespace
}  // namespace ripsnav
