// goal.region: "at the goal" is a geodesic distance (the default with the geodesic heuristic) or
// a straight one (ball). A wall between the start and the goal makes them differ: the ball holds
// the start, the geodesic region does not.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "coordination/mission/heuristic.hpp"
#include "coordination/mission/world_env.hpp"
#include "coordination/modes/local_planners.hpp"
#include "maps/input_error.hpp"
#include "tests/cli/cli_runner.hpp"

namespace ripsnav::test {
namespace {

namespace fs = std::filesystem;

// 60 x 40 cells at 1 unit per cell; a wall at x in [30, 31] from the bottom up to y = 34.
std::string wall_map() {
  std::string m = "type octile\nheight 40\nwidth 60\nmap\n";
  for (int row = 0; row < 40; ++row) {
    const int y = 39 - row;  // the first row is the top one
    std::string line(60, '.');
    if (y < 34) line[30] = '@';
    m += line + "\n";
  }
  return m;
}

class GoalRegion : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = scratch_dir("goal_region");
    std::ofstream(dir_ / "wall.map") << wall_map();
  }
  Scenario scenario(const std::string& goal_keys, const std::string& heuristic = "geodesic") {
    const std::string text =
        "dim: 2\nmap: {file: wall.map, resolution: 1.0}\nradius: 10\n"
        "robots: {count: 6, radius: 1.0, start: [15, 10], seed: 2}\n"
        "goal: {position: [45, 10]" + goal_keys + "}\nheuristic: " + heuristic + "\nmax_steps: 400\n";
    return parse_scenario(text, (dir_ / "s.yaml").string());
  }
  fs::path dir_;
};

TEST_F(GoalRegion, BallHoldsTheStartBehindTheWall) {
  Session session = open_session(scenario(", radius: 40, region: ball"), SessionOptions{});
  const MissionSummary& sum = session.run();
  EXPECT_EQ(sum.status, MissionStatus::Reached);
  EXPECT_EQ(sum.steps, 1);  // every robot was inside the ball after the first step
  EXPECT_EQ(sum.goal_region, ripsnav::GoalRegion::Ball);
}

TEST_F(GoalRegion, GeodesicRegionNeedsTheWayAroundTheWall) {
  const Scenario s = scenario(", radius: 40");  // region: auto -> geodesic
  EXPECT_EQ(goal_region(s), ripsnav::GoalRegion::Geodesic);
  Session session = open_session(s, SessionOptions{});
  const MissionSummary& sum = session.run();
  ASSERT_EQ(sum.status, MissionStatus::Reached);
  EXPECT_GT(sum.steps, 5);
  EXPECT_EQ(sum.goal_region, ripsnav::GoalRegion::Geodesic);
  EXPECT_EQ(sum.goal_radius, 40.0);
  // Gathered: every robot within geodesic distance 40, by a field built here.
  const ScenarioWorld w = load_world(s);
  const WorldEnvironment<2> env(std::get<World2>(w.world), 1.0, 10.0);
  const auto h = make_geodesic<2>(env, Vec2(45, 10), {}, 1.0);
  const std::span<const double> p = session.positions();
  double mean = 0;
  for (std::size_t i = 0; i < p.size() / 2; ++i) {
    const double v = h->value(Vec2(p[2 * i], p[2 * i + 1]));
    EXPECT_LE(v, 40.0) << i;
    mean += v;
  }
  EXPECT_DOUBLE_EQ(sum.final_mean_goal_distance, mean / static_cast<double>(p.size() / 2));
}

TEST_F(GoalRegion, AutoGeodesicRadiusHoldsTheTeam) {
  // 6 robots at spacing 8.5 around a goal in the open right half: the radius is the field's
  // value_holding(6, 8.5) plus 8.5, from a field built here.
  const Scenario s = scenario("");
  Session session = open_session(s, SessionOptions{});
  const ScenarioWorld w = load_world(s);
  const WorldEnvironment<2> env(std::get<World2>(w.world), 1.0, 10.0);
  const auto h = make_geodesic<2>(env, Vec2(45, 10), {}, 1.0);
  EXPECT_EQ(session.goal_radius(), *h->value_holding(6, 8.5) + 8.5);
  // The second centre lies about 8.5 from the first (the goal node is within 0.4 of the goal).
  EXPECT_GE(session.goal_radius(), 8.5 + 8.1);
  const MissionSummary& sum = session.run();
  EXPECT_EQ(sum.status, MissionStatus::Reached);
  EXPECT_EQ(sum.goal_radius, session.goal_radius());
}

TEST_F(GoalRegion, GeodesicNeedsTheGeodesicHeuristic) {
  try {
    scenario(",\n  region: geodesic", "euclidean");
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("s.yaml:6:11:"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("heuristic: geodesic"), std::string::npos) << e.what();
  }
  // auto follows the heuristic.
  EXPECT_EQ(goal_region(scenario("", "euclidean")), ripsnav::GoalRegion::Ball);
  EXPECT_EQ(goal_region(scenario(", region: ball")), ripsnav::GoalRegion::Ball);
}

}  // namespace
}  // namespace ripsnav::test
