#include "render/run_reader.hpp"

#include <gtest/gtest.h>

#include "maps/input_error.hpp"
#include "tests/render/fixture.hpp"

namespace ripsnav::render {
namespace {

using testing::add_second_push;
using testing::fixture_dir;
using testing::replace_in;
using testing::scratch_copy;

TEST(RunReader, ReadsThe2dFixture) {
  const RunData run = read_run(fixture_dir("render_fixture_2d").string());
  EXPECT_EQ(run.dim, 2);
  EXPECT_EQ(run.num_robots, 6);
  EXPECT_EQ(run.last_step, 2);
  ASSERT_EQ(run.frames.size(), 3u);
  EXPECT_EQ(run.frames[1].step, 1);
  EXPECT_EQ(run.frames[1].pos[5], Vec3(17, 7, 0));
  EXPECT_FALSE(run.frames[1].failed[1]);
  EXPECT_TRUE(run.frames[2].failed[1]);
  EXPECT_EQ(run.summary.R, 6);
  EXPECT_EQ(run.summary.r, 0.5);
  EXPECT_EQ(run.summary.delta, 0.5);
  EXPECT_EQ(run.summary.goal, Vec3(36, 25, 0));
  EXPECT_EQ(run.summary.goal_radius, 3);
  EXPECT_EQ(run.summary.status, "reached");
  EXPECT_EQ(run.summary.mode, "centralized");
  EXPECT_EQ(run.summary.steps, 2);
  // Frames 0, 1, 2 show rows 1, 2 (row 3 does not exist).
  ASSERT_EQ(run.plans.size(), 2u);
  const PlanRow& p1 = run.plans.at(1);
  EXPECT_EQ(p1.frontier_kind, "fence");
  ASSERT_TRUE(p1.frontier.has_value());
  EXPECT_EQ(*p1.frontier, Vec3(17, 7, 0));
  EXPECT_EQ(p1.tail, 1);
  EXPECT_EQ(p1.path, (std::vector<int>{1, 3, 5}));
  EXPECT_EQ(p1.fence, (std::vector<int>{4, 5}));
  EXPECT_EQ(p1.viewers, (std::vector<int>{5}));
  EXPECT_EQ(p1.num_pushes(), 1);  // pushes.csv has push 0 only
  EXPECT_EQ(p1.start_s, 0);
  EXPECT_EQ(p1.duration_s, 1.5);
  EXPECT_EQ(run.plans.at(2).start_s, 1.5);
  // The schedule time at the end of each trajectory step: the sum of duration_s up to it.
  EXPECT_EQ(run.frames[0].clock_s, 0);
  EXPECT_EQ(run.frames[1].clock_s, 1.5);
  EXPECT_EQ(run.frames[2].clock_s, 3);
  ASSERT_EQ(run.moves.at(1).size(), 3u);
  EXPECT_EQ(run.moves.at(1)[0].robot, 5);
  EXPECT_EQ(run.moves.at(1)[0].from, Vec3(14, 5, 0));
  EXPECT_EQ(run.moves.at(1)[0].to, Vec3(17, 7, 0));
  EXPECT_EQ(run.moves.at(1)[0].push, 0);
  EXPECT_EQ(run.moves.at(1)[0].t_start, 0);
  EXPECT_EQ(run.moves.at(1)[0].t_end, 1.5);
  EXPECT_EQ(run.moves.at(2)[2].robot, 0);
  EXPECT_EQ(run.moves.at(2)[2].order, 2);
  ASSERT_TRUE(run.world.has_value());
  EXPECT_EQ(std::get<World2>(*run.world).obstacles().size(), 2u);
}

TEST(RunReader, ReadsThe3dFixture) {
  const RunData run = read_run(fixture_dir("render_fixture_3d").string());
  EXPECT_EQ(run.dim, 3);
  EXPECT_EQ(run.num_robots, 5);
  ASSERT_EQ(run.frames.size(), 2u);
  EXPECT_EQ(run.frames[1].pos[4], Vec3(8, 9, 7));
  ASSERT_TRUE(run.plans.at(1).frontier.has_value());
  EXPECT_EQ(*run.plans.at(1).frontier, Vec3(8, 9, 7));
  EXPECT_EQ(run.plans.at(1).fence, (std::vector<int>{1, 2, 4}));
  EXPECT_EQ(run.moves.at(1)[1].to, Vec3(7, 6, 4));
  EXPECT_EQ(std::get<World3>(*run.world).triangles().size(), 12u);
}

std::vector<int> steps_of(const RunData& run) {
  std::vector<int> s;
  for (const auto& f : run.frames) s.push_back(f.step);
  return s;
}

TEST(RunReader, SelectsSteps) {
  const std::string dir = fixture_dir("render_fixture_2d").string();
  EXPECT_EQ(steps_of(read_run(dir, {1, std::nullopt, 1})), (std::vector<int>{1, 2}));
  EXPECT_EQ(steps_of(read_run(dir, {0, 1, 1})), (std::vector<int>{0, 1}));
  EXPECT_EQ(steps_of(read_run(dir, {0, std::nullopt, 2})), (std::vector<int>{0, 2}));
  const RunData one = read_run(dir, {1, 1, 1});
  EXPECT_EQ(steps_of(one), (std::vector<int>{1}));
  // Only the plan of the shown frame is kept.
  ASSERT_EQ(one.plans.size(), 1u);
  EXPECT_EQ(one.plans.begin()->first, 2);
  ASSERT_EQ(one.moves.size(), 1u);
  EXPECT_EQ(one.moves.begin()->first, 2);
}

TEST(RunReader, RejectsAnEmptySelection) {
  const std::string dir = fixture_dir("render_fixture_2d").string();
  try {
    read_run(dir, {5, std::nullopt, 1});
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file, "--from");
    EXPECT_NE(e.message.find("0..2"), std::string::npos) << e.what();
  }
  EXPECT_THROW(read_run(dir, {0, std::nullopt, 0}), InputError);
  EXPECT_THROW(read_run(dir, {2, 1, 1}), InputError);
}

TEST(RunReader, ReadsEveryPushOfAStep) {
  const auto run = scratch_copy("render_fixture_2d");
  add_second_push(run);
  const RunData d = read_run(run.string());
  const PlanRow& p1 = d.plans.at(1);
  ASSERT_EQ(p1.num_pushes(), 2);
  EXPECT_EQ(&p1.push(0), static_cast<const PushRow*>(&p1));  // push 0 is the steps.csv row
  const PushRow& q = p1.push(1);
  EXPECT_EQ(q.frontier_kind, "degenerate-edge");
  ASSERT_TRUE(q.frontier.has_value());
  EXPECT_EQ(*q.frontier, Vec3(12, 9, 0));
  EXPECT_EQ(q.tail, 0);
  EXPECT_EQ(q.fence, (std::vector<int>{2, 3}));
  EXPECT_EQ(q.viewers, (std::vector<int>{3}));
  EXPECT_EQ(q.path, (std::vector<int>{0, 2}));
  EXPECT_EQ(d.plans.at(2).num_pushes(), 1);
  const auto& m = d.moves.at(1);
  ASSERT_EQ(m.size(), 5u);
  EXPECT_EQ(m[3].push, 1);
  EXPECT_EQ(m[3].order, 0);
  EXPECT_EQ(m[3].robot, 2);
  EXPECT_EQ(m[3].t_start, 0.5);
  EXPECT_EQ(m[3].t_end, 1);
  EXPECT_EQ(m[4].push, 1);
  EXPECT_EQ(m[4].order, 1);
}

TEST(RunReader, PushesCsvIsOptional) {
  const auto run = scratch_copy("render_fixture_2d");
  add_second_push(run);
  std::filesystem::remove(run / "pushes.csv");
  const RunData d = read_run(run.string());
  EXPECT_EQ(d.plans.at(1).num_pushes(), 1);  // only push 0 is known
  EXPECT_EQ(d.moves.at(1).size(), 5u);
}

TEST(RunReader, PathsWithoutTimesAreRefused) {
  // The format of run folders from before timed schedules.
  const auto run = scratch_copy("render_fixture_2d");
  testing::write_text(run / "paths.csv",
                      "step,order,robot,from_x,from_y,to_x,to_y\n1,0,5,14,5,17,7\n");
  try {
    read_run(run.string());
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.line, 1) << e.what();
    EXPECT_NE(e.message.find("step,push,order,robot,from_x,from_y,to_x,to_y,t_start,t_end"),
              std::string::npos)
        << e.what();
  }
}

class MissingFile : public ::testing::TestWithParam<const char*> {};

TEST_P(MissingFile, IsAnInputErrorNamingTheFile) {
  const auto run = scratch_copy("render_fixture_2d");
  std::filesystem::remove(run / GetParam());
  try {
    read_run(run.string());
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file, (run / GetParam()).string());
    EXPECT_NE(e.message.find("missing"), std::string::npos) << e.what();
  }
}

INSTANTIATE_TEST_SUITE_P(RunReader, MissingFile,
                         ::testing::Values("world.json", "summary.json", "trajectory.csv",
                                           "steps.csv", "paths.csv"));

// Corrupts one line of one file and expects an error at that line mentioning `what`.
struct Corruption {
  const char* file;
  const char* from;
  const char* to;
  int line;
  const char* what;
};

class CorruptFile : public ::testing::TestWithParam<Corruption> {};

TEST_P(CorruptFile, IsAnInputErrorAtTheLine) {
  const Corruption c = GetParam();
  const auto run = scratch_copy("render_fixture_2d");
  replace_in(run / c.file, c.from, c.to);
  try {
    read_run(run.string());
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file, (run / c.file).string()) << e.what();
    EXPECT_EQ(e.line, c.line) << e.what();
    EXPECT_NE(e.message.find(c.what), std::string::npos) << e.what();
  }
}

INSTANTIATE_TEST_SUITE_P(
    RunReader, CorruptFile,
    ::testing::Values(
        Corruption{"trajectory.csv", "1,3,14,5,active", "1,3,abc,5,active", 11, "number for x"},
        Corruption{"trajectory.csv", "1,3,14,5,active", "1,3,14,5,asleep", 11, "state"},
        Corruption{"trajectory.csv", "1,3,14,5,active", "1,4,14,5,active", 11, "expected robot 3"},
        Corruption{"trajectory.csv", "2,0,6,7.5,active", "3,0,6,7.5,active", 14, "expected step 2"},
        Corruption{"trajectory.csv", "step,robot,x,y,state", "step,robot,x,y", 1,
                   "no column 'state'"},
        Corruption{"trajectory.csv", "1,5,17,7,active\n", "", 8, "expected 6 robots"},
        Corruption{"steps.csv", "4;5,5,1;3;5", "4;5,5,1;3;9", 2, "robot ids in 0..5"},
        Corruption{"steps.csv", "1,fence,17,7,1", "1,fence,17,x,1", 2, "frontier_y"},
        Corruption{"steps.csv", "2,fence", "1,fence", 3, "ascending"},
        Corruption{"paths.csv", "1,0,1,3,10,7", "1,0,2,3,10,7", 3, "expected push 0 order 1"},
        Corruption{"paths.csv", "1,0,1,3,10,7", "1,2,0,3,10,7", 3, "or push 1 order 0"},
        Corruption{"paths.csv", "1,0,0,5,14,5,17,7,0,1.5", "1,1,0,5,14,5,17,7,0,1.5", 2,
                   "expected push 0 order 0"},
        Corruption{"paths.csv", "1,0,0,5,14,5,17,7,0,1.5", "1,0,0,5,14,5,17,7,0", 2, "t_end"},
        Corruption{"paths.csv", "1,0,0,5,14,5,17,7,0,1.5", "1,0,0,5,14,5,17,7,1,0.5", 2,
                   "expected 0 <= t_start <= t_end"},
        Corruption{"paths.csv", "1,0,0,5,14,5,17,7,0,1.5", "1,0,0,5,14,5,17,7,0,1.75", 2,
                   "expected t_end <= the step's duration_s in steps.csv (1.5), got '1.75'"},
        Corruption{"steps.csv", ",1,1.5,0.2", ",1,-1.5,0.2", 2, "expected duration_s >= 0"},
        Corruption{"pushes.csv", "2,0,fence", "2,1,fence", 3, "expected push 0"},
        Corruption{"pushes.csv", "2,0,fence,15,13,0", "2,0,fence,15,13,7", 3, "tail in -1..5"},
        Corruption{"summary.json", "\"radius\": 6,", "\"radius\": 6", 9, "valid JSON"}));

TEST(RunReader, SummaryKeysAreChecked) {
  const auto run = scratch_copy("render_fixture_2d");
  replace_in(run / "summary.json", "\"radius\": 6,", "\"radius\": -6,");
  try {
    read_run(run.string());
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(e.message.find("'radius'"), std::string::npos) << e.what();
  }
  replace_in(run / "summary.json", "\"radius\": -6,", "\"radius\": 6,");
  replace_in(run / "summary.json", "\"goal\": [36, 25],", "\"goal\": [36, 25, 1],");
  EXPECT_THROW(read_run(run.string()), InputError);
}

TEST(RunReader, DimensionsMustAgree) {
  const auto run = scratch_copy("render_fixture_2d");
  replace_in(run / "summary.json", "\"dim\": 2,", "\"dim\": 3,");
  try {
    read_run(run.string());
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(e.message.find("dim 2"), std::string::npos) << e.what();
  }
}

TEST(RunReader, DropsAnIncompleteLastStep) {
  // An interrupted run may end inside a step; the complete steps are still shown.
  const auto run = scratch_copy("render_fixture_2d");
  replace_in(run / "trajectory.csv", "2,5,17,7,active\n", "");
  const RunData d = read_run(run.string());
  EXPECT_EQ(d.last_step, 1);
  EXPECT_EQ(d.frames.size(), 2u);
}

TEST(RunReader, NotADirectory) { EXPECT_THROW(read_run("/nonexistent/run"), InputError); }

}  // namespace
}  // namespace ripsnav::render
