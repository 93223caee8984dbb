#include "render/timeline.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "maps/input_error.hpp"
#include "render/scene_builder.hpp"
#include "tests/render/fixture.hpp"

namespace ripsnav::render {
namespace {

using testing::fixture_dir;
using testing::replace_in;
using testing::scratch_copy;

std::vector<double> clocks(const std::vector<FrameTime>& ft) {
  std::vector<double> out;
  for (const FrameTime& f : ft) out.push_back(*f.clock_s);
  return out;
}

TEST(RenderTimeline, StepFramesAreOnePerStepWithoutTimes) {
  const RunData run = read_run(fixture_dir("render_fixture_2d").string());
  const auto ft = step_frames(run);
  ASSERT_EQ(ft.size(), 3u);
  for (std::size_t i = 0; i < ft.size(); ++i) {
    EXPECT_EQ(ft[i].frame, i);
    EXPECT_FALSE(ft[i].local_s.has_value());
    EXPECT_FALSE(ft[i].clock_s.has_value());
  }
}

// One step of 3 s at 2 fps: 0, 0.5, ..., 2.5, then the end 3: seven frames.
TEST(RenderTimeline, SamplesOneStepAndEndsOnTheFinalConfiguration) {
  const RunData run = read_run(testing::timed_run().string());
  const auto ft = sample_schedule(run, 2, 10000);
  EXPECT_EQ(clocks(ft), (std::vector<double>{0, 0.5, 1, 1.5, 2, 2.5, 3}));
  for (std::size_t i = 0; i + 1 < ft.size(); ++i) {
    EXPECT_EQ(ft[i].frame, 0u) << i;
    EXPECT_EQ(*ft[i].local_s, 0.5 * double(i)) << i;
  }
  EXPECT_EQ(ft.back().frame, 1u);
  EXPECT_FALSE(ft.back().local_s.has_value());
}

// Robot 0 moves (2,2) -> (4,2) during [0,2], robot 1 (2,6) -> (2,10) during [1,3], robot 2 stands.
TEST(RenderTimeline, PositionsFollowTheTimedMoves) {
  const RunData run = read_run(testing::timed_run().string());
  const auto ft = sample_schedule(run, 2, 10000);
  ASSERT_EQ(ft.size(), 7u);
  const std::vector<std::vector<Vec3>> expected = {
      {Vec3(2, 2, 0), Vec3(2, 6, 0), Vec3(5, 4, 0)},    // t 0: both stand at from
      {Vec3(2.5, 2, 0), Vec3(2, 6, 0), Vec3(5, 4, 0)},  // t 0.5: robot 1 waits for t_start 1
      {Vec3(3, 2, 0), Vec3(2, 6, 0), Vec3(5, 4, 0)},    // t 1: robot 1 starts
      {Vec3(3.5, 2, 0), Vec3(2, 7, 0), Vec3(5, 4, 0)},  // t 1.5: both move
      {Vec3(4, 2, 0), Vec3(2, 8, 0), Vec3(5, 4, 0)},    // t 2: robot 0 arrives
      {Vec3(4, 2, 0), Vec3(2, 9, 0), Vec3(5, 4, 0)},    // t 2.5: robot 0 stands at to
      {Vec3(4, 2, 0), Vec3(2, 10, 0), Vec3(5, 4, 0)},   // t 3: trajectory step 1
  };
  for (std::size_t i = 0; i < ft.size(); ++i) {
    const RobotFrame f = positions_at(run, ft[i]);
    EXPECT_EQ(f.pos, expected[i]) << "frame " << i;
    EXPECT_EQ(f.step, int(ft[i].frame));
  }
}

// Two steps of 1.5 s at 1 fps: t 1 is 1 s into step 1, t 2 is 0.5 s into step 2, then t 3.
TEST(RenderTimeline, CrossesStepEnds) {
  const RunData run = read_run(fixture_dir("render_fixture_2d").string());
  const auto ft = sample_schedule(run, 1, 10000);
  EXPECT_EQ(clocks(ft), (std::vector<double>{0, 1, 2, 3}));
  EXPECT_EQ(ft[1].frame, 0u);
  EXPECT_EQ(*ft[1].local_s, 1);
  EXPECT_EQ(ft[2].frame, 1u);
  EXPECT_EQ(*ft[2].local_s, 0.5);
  EXPECT_EQ(ft[3].frame, 2u);
  EXPECT_FALSE(ft[3].local_s.has_value());
  // Step 2, robot 4: (12,10) -> (15,13) during [0,1.5]; a third of the way at 0.5 s. fl(0.5/1.5)
  // times 3 is 1 - 2^-54 before rounding, a tie that rounds to the even 1.
  const RobotFrame f = positions_at(run, ft[2]);
  EXPECT_EQ(f.pos[4], Vec3(13, 11, 0));
  EXPECT_EQ(f.pos[1], Vec3(10, 7, 0));  // no move in step 2
  // The failure of robot 1 shows from trajectory step 2 on, not while step 2 moves.
  EXPECT_FALSE(f.failed[1]);
}

TEST(RenderTimeline, FromAndToBoundTheSampledSpan) {
  const std::string dir = fixture_dir("render_fixture_2d").string();
  const RunData one = read_run(dir, {1, 1, 1});
  const auto ft = sample_schedule(one, 4, 10000);
  ASSERT_EQ(ft.size(), 1u);  // a single step: its configuration at t 1.5
  EXPECT_EQ(*ft[0].clock_s, 1.5);
  const RunData tail = read_run(dir, {1, std::nullopt, 1});
  EXPECT_EQ(clocks(sample_schedule(tail, 1, 10000)), (std::vector<double>{1.5, 2.5, 3}));
}

TEST(RenderTimeline, AStepWithSeveralMovesOfOneRobotFollowsTheStartedOne) {
  const auto dir = testing::timed_run();
  // Robot 0 moves on in push 1 during [2.5,3]: (4,2) -> (4,3).
  replace_in(dir / "paths.csv", "1,0,1,1,2,6,2,10,1,3\n",
             "1,0,1,1,2,6,2,10,1,3\n1,1,0,0,4,2,4,3,2.5,3\n");
  const RunData run = read_run(dir.string());
  const auto ft = sample_schedule(run, 4, 10000);  // t = 0, 0.25, ..., 2.75, 3
  ASSERT_EQ(ft.size(), 13u);
  EXPECT_EQ(positions_at(run, ft[0]).pos[0], Vec3(2, 2, 0));     // before both moves
  EXPECT_EQ(positions_at(run, ft[9]).pos[0], Vec3(4, 2, 0));     // t 2.25: between them
  EXPECT_EQ(positions_at(run, ft[11]).pos[0], Vec3(4, 2.5, 0));  // t 2.75: half way up
}

TEST(RenderTimeline, TooManyFramesIsAnInputError) {
  const RunData run = read_run(testing::timed_run().string());
  EXPECT_EQ(sample_schedule(run, 2, 7).size(), 7u);
  try {
    sample_schedule(run, 2, 6);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file, "--fps");
    EXPECT_EQ(e.message,
              "2 frames per second over steps 0..1 (3.00 s of schedule) make about 7 frames, more "
              "than --max-frames 6; lower --fps, narrow --from/--to or raise --max-frames");
  }
  // A huge rate stops at the cap instead of allocating.
  EXPECT_THROW(sample_schedule(run, 1e300, 1000), InputError);
}

TEST(RenderTimeline, BadRatesAreInputErrors) {
  const RunData run = read_run(testing::timed_run().string());
  for (const double f : {0.0, -1.0, std::numeric_limits<double>::infinity(),
                         std::numeric_limits<double>::quiet_NaN()}) {
    EXPECT_THROW(sample_schedule(run, f, 100), InputError) << f;
  }
}

TEST(RenderTimeline, NeedsEveryTrajectoryStep) {
  const auto dir = scratch_copy("render_fixture_2d");
  replace_in(dir / "summary.json", "\"steps\": 2,", "\"steps\": 2, \"trajectory_every\": 2,");
  std::string t = testing::slurp(dir / "trajectory.csv");
  t.erase(t.find("1,0,"), t.find("2,0,") - t.find("1,0,"));
  testing::write_text(dir / "trajectory.csv", t);
  const RunData run = read_run(dir.string());
  ASSERT_EQ(run.frames.size(), 2u);
  try {
    sample_schedule(run, 1, 100);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file, "--fps");
    EXPECT_NE(e.message.find("records 0 then 2, trajectory_every 2"), std::string::npos)
        << e.what();
  }
}

// The scene of a sampled frame: the team in mid-motion, the step's plan, the time in the text.
TEST(RenderTimeline, SceneOfASampledFrame) {
  const RunData run = read_run(testing::timed_run().string());
  const auto ft = sample_schedule(run, 2, 10000);
  const Scene s = build_scene(run, ft[3], SceneDef{});
  ASSERT_EQ(s.balls.size(), 3u);
  EXPECT_EQ(s.balls[0].c, (P3{3.5f, 2, 0}));
  EXPECT_EQ(s.balls[1].c, (P3{2, 7, 0}));
  EXPECT_EQ(s.balls[0].fill, SceneDef{}.palette.robot[std::size_t(RobotRole::Head)]);
  EXPECT_EQ(s.balls[1].fill, SceneDef{}.palette.robot[std::size_t(RobotRole::Tail)]);
  ASSERT_EQ(s.arrows.size(), 2u);
  EXPECT_EQ(s.arrows[1].from, (P3{2, 6, 0}));  // the whole move stays drawn
  EXPECT_EQ(s.overlay[0], "step 0/1   t 1.50 s   robots 3   status reached   centralized");
  EXPECT_EQ(s.overlay[1], "next: frontier fence, path of 2, 2 moves");
  // The last frame is the final configuration.
  const Scene e = build_scene(run, ft.back(), SceneDef{});
  EXPECT_EQ(e.balls[1].c, (P3{2, 10, 0}));
  EXPECT_EQ(e.overlay[0], "step 1/1   t 3.00 s   robots 3   status reached   centralized");
  EXPECT_EQ(e.overlay[1], "final configuration");
}

}  // namespace
}  // namespace ripsnav::render
