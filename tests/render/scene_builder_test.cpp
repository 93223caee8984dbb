#include "render/scene_builder.hpp"

#include <gtest/gtest.h>

#include <algorithm>

#include "tests/render/fixture.hpp"

namespace ripsnav::render {
namespace {

using testing::fixture_dir;

int count_color(const std::vector<Line>& lines, const Color& c) {
  return int(
      std::count_if(lines.begin(), lines.end(), [&](const Line& l) { return l.color == c; }));
}

// A one-frame run in a 20 x 20 world with the given robots and obstacles.
RunData tiny_run(const std::vector<Vec3>& pos, std::vector<Polygon> obstacles, double R, double r) {
  RunData run;
  run.dim = 2;
  run.num_robots = int(pos.size());
  Aabb2 b;
  b.min = Vec2(-10, -10);
  b.max = Vec2(20, 20);
  run.world = World2::create(b, std::move(obstacles), "test");
  run.summary.R = R;
  run.summary.r = r;
  run.summary.delta = 0.5;
  run.summary.goal = Vec3(15, 15, 0);
  RobotFrame f;
  f.pos = pos;
  f.failed.assign(pos.size(), false);
  run.frames.push_back(f);
  return run;
}

Polygon box(double x0, double y0, double x1, double y1) {
  Polygon p;
  p.outer = {Vec2(x0, y0), Vec2(x1, y0), Vec2(x1, y1), Vec2(x0, y1)};
  return p;
}

TEST(SceneBuilder, RolesFollowThePlanOfTheNextStep) {
  const RunData run = read_run(fixture_dir("render_fixture_2d").string());
  // Frame 0 shows row 1: path 1;3;5.
  const auto r0 = robot_roles(run, 0);
  EXPECT_EQ(r0, (std::vector<RobotRole>{RobotRole::Idle, RobotRole::Tail, RobotRole::Idle,
                                        RobotRole::OnPath, RobotRole::Idle, RobotRole::Head}));
  // Frame 2 has no next row; robot 1 failed.
  const auto r2 = robot_roles(run, 2);
  EXPECT_EQ(r2, (std::vector<RobotRole>{RobotRole::Idle, RobotRole::Failed, RobotRole::Idle,
                                        RobotRole::Idle, RobotRole::Idle, RobotRole::Idle}));
}

TEST(SceneBuilder, EveryPushOfTheNextStepIsShown) {
  const auto dir = testing::scratch_copy("render_fixture_2d");
  testing::add_second_push(dir);
  const RunData run = read_run(dir.string());
  // Push 0: path 1;3;5; push 1: path 0;2. Robot 0 is push 1's tail, robot 2 its head.
  EXPECT_EQ(robot_roles(run, 0),
            (std::vector<RobotRole>{RobotRole::Tail, RobotRole::Tail, RobotRole::Head,
                                    RobotRole::OnPath, RobotRole::Idle, RobotRole::Head}));
  const SceneDef def;
  const Scene s = build_scene(run, 0, def);
  ASSERT_EQ(s.markers.size(), 2u);  // both frontier nodes, in push order
  EXPECT_EQ(s.markers[0].c, (P3{17, 7, 0}));
  EXPECT_EQ(s.markers[1].c, (P3{12, 9, 0}));
  EXPECT_EQ(count_color(s.lines, def.palette.frontier_fence), 2);  // fences 4;5 and 2;3
  EXPECT_EQ(s.arrows.size(), 5u);
  EXPECT_EQ(s.arrows[3].from, (P3{6, 7.5f, 0}));
  EXPECT_EQ(s.arrows[3].to, (P3{8, 8, 0}));
  EXPECT_EQ(s.overlay[1], "next: 2 pushes, frontier fence/degenerate-edge, paths of 3/2, 5 moves");
}

TEST(SceneBuilder, TailBeatsHeadBeatsOnPathAcrossPushes) {
  const auto dir = testing::scratch_copy("render_fixture_2d");
  // Push 1 runs 5 -> 3 -> 1: robot 5 (push 0's head) becomes a tail, robot 1 stays a tail.
  testing::replace_in(dir / "pushes.csv", "1,0,fence,17,7,1,3,4;5,5,1;3;5\n",
                      "1,0,fence,17,7,1,3,4;5,5,1;3;5\n1,1,fence,8,4,5,3,3;4,4,5;3;1\n");
  const RunData run = read_run(dir.string());
  EXPECT_EQ(robot_roles(run, 0),
            (std::vector<RobotRole>{RobotRole::Idle, RobotRole::Tail, RobotRole::Idle,
                                    RobotRole::OnPath, RobotRole::Idle, RobotRole::Tail}));
}

TEST(SceneBuilder, FixtureFrameContents) {
  const RunData run = read_run(fixture_dir("render_fixture_2d").string());
  const SceneDef def;
  const Scene s = build_scene(run, 0, def);
  EXPECT_EQ(s.dim, 2);
  EXPECT_EQ(s.bounds_min, (P3{0, 0, 0}));
  EXPECT_EQ(s.bounds_max, (P3{40, 30, 0}));
  EXPECT_EQ(s.obstacle_rings.size(), 3u);  // square, its hole, triangle
  ASSERT_EQ(s.balls.size(), 6u);
  EXPECT_EQ(s.balls[5].c, (P3{14, 5, 0}));
  EXPECT_EQ(s.balls[5].fill, def.palette.robot[size_t(RobotRole::Head)]);
  EXPECT_EQ(s.balls[1].fill, def.palette.robot[size_t(RobotRole::Tail)]);
  EXPECT_FLOAT_EQ(s.balls[0].radius, 0.5f);
  ASSERT_EQ(s.arrows.size(), 3u);
  EXPECT_EQ(s.arrows[0].from, (P3{14, 5, 0}));
  EXPECT_EQ(s.arrows[0].to, (P3{17, 7, 0}));
  // Frontier diamond and the goal region.
  ASSERT_EQ(s.markers.size(), 1u);
  EXPECT_EQ(s.markers[0].c, (P3{17, 7, 0}));
  ASSERT_EQ(s.regions.size(), 1u);
  EXPECT_EQ(s.regions[0].c, (P3{36, 25, 0}));
  EXPECT_FLOAT_EQ(s.regions[0].radius, 3.0f);
  // The frontier's fence 4;5 is highlighted once.
  EXPECT_EQ(count_color(s.lines, def.palette.frontier_fence), 1);
  EXPECT_GT(count_color(s.lines, def.palette.fence), 0);
  EXPECT_FALSE(s.triangles.empty());
  EXPECT_EQ(s.team_min, (P3{4, 4, 0}));
  EXPECT_EQ(s.team_max, (P3{14, 10, 0}));
  ASSERT_EQ(s.overlay.size(), 2u);
  EXPECT_EQ(s.overlay[0], "step 0/2   robots 6   status reached   centralized");
  EXPECT_EQ(s.overlay[1], "next: frontier fence, path of 3, 3 moves");
}

TEST(SceneBuilder, LastFrameHasNoPlanAndShowsTheFailure) {
  const RunData run = read_run(fixture_dir("render_fixture_2d").string());
  const Scene s = build_scene(run, 2);
  EXPECT_TRUE(s.arrows.empty());
  ASSERT_EQ(s.markers.size(), 0u);
  EXPECT_TRUE(s.balls[1].crossed);
  EXPECT_EQ(s.overlay[0], "step 2/2   robots 6 (1 failed)   status reached   centralized");
  EXPECT_EQ(s.overlay[1], "final configuration");
}

TEST(SceneBuilder, FailedRobotsTakeNoPartInTheComplex) {
  // Robots 0 and 2 are 8 apart (R = 6) and only connected through robot 1.
  RunData run = tiny_run({Vec3(0, 0, 0), Vec3(4, 0, 0), Vec3(8, 0, 0)}, {}, 6, 0.1);
  EXPECT_EQ(build_scene(run, 0).lines.size(), 2u + 0u + 2u);  // 2 edges + 2 fence edges
  run.frames[0].failed[1] = true;
  SceneDef def;
  def.fences = false;
  EXPECT_TRUE(build_scene(run, 0, def).lines.empty());
}

TEST(SceneBuilder, SensingEdgesMissObstacles) {
  // Edge (0,1) crosses the wall, edge (2,3) passes above it.
  const RunData run = tiny_run({Vec3(0, 0, 0), Vec3(10, 0, 0), Vec3(0, 5, 0), Vec3(10, 5, 0)},
                               {box(4, -1, 6, 1)}, 10.5, 0.1);
  SceneDef def;
  def.fences = false;
  const Scene s = build_scene(run, 0, def);
  // Edges: (0,1) blocked, (0,2) seen, (1,3) seen, (2,3) seen; the diagonals are longer than R.
  EXPECT_EQ(count_color(s.lines, def.palette.comm_edge), 1);
  EXPECT_EQ(count_color(s.lines, def.palette.sensing_edge), 3);
  // Blocked edges are drawn first (under the seen ones).
  EXPECT_EQ(s.lines[0].color, def.palette.comm_edge);
  EXPECT_EQ(s.lines[0].a, (P3{0, 0, 0}));
  EXPECT_EQ(s.lines[0].b, (P3{10, 0, 0}));
}

TEST(SceneBuilder, TouchingAnObstacleBlocksSight) {
  // The segment runs along the wall's top edge (closed obstacles).
  const RunData run = tiny_run({Vec3(0, 1, 0), Vec3(10, 1, 0)}, {box(4, -1, 6, 1)}, 10.5, 0.1);
  SceneDef def;
  def.fences = false;
  EXPECT_EQ(count_color(build_scene(run, 0, def).lines, def.palette.comm_edge), 1);
}

TEST(SceneBuilder, BodiesOccludeSight) {
  // Robot 1 sits on segment 0-2; with r = 0.5 it blocks it. Moved 0.5 off the segment it touches
  // (distance == r still blocks); 0.6 off it does not.
  SceneDef def;
  def.fences = false;
  def.simplices = false;
  for (const auto& [dy, blocked] : {std::pair{0.0, 1}, std::pair{0.5, 1}, std::pair{0.6, 0}}) {
    const RunData run = tiny_run({Vec3(0, 0, 0), Vec3(5, dy, 0), Vec3(10, 0, 0)}, {}, 10.5, 0.5);
    const Scene s = build_scene(run, 0, def);
    EXPECT_EQ(count_color(s.lines, def.palette.comm_edge), blocked) << dy;
    EXPECT_EQ(count_color(s.lines, def.palette.sensing_edge), 3 - blocked) << dy;
  }
}

TEST(SceneBuilder, LayersCanBeSwitchedOff) {
  const RunData run = read_run(fixture_dir("render_fixture_2d").string());
  SceneDef def;
  def.edges = def.sensing = def.simplices = def.fences = def.path = def.goal = def.text = false;
  const Scene s = build_scene(run, 0, def);
  EXPECT_TRUE(s.lines.empty());
  EXPECT_TRUE(s.triangles.empty());
  EXPECT_TRUE(s.arrows.empty());
  EXPECT_TRUE(s.markers.empty());
  EXPECT_TRUE(s.regions.empty());
  EXPECT_TRUE(s.overlay.empty());
  ASSERT_EQ(s.balls.size(), 6u);
  for (const Ball& b : s.balls) EXPECT_EQ(b.fill, def.palette.robot[size_t(RobotRole::Idle)]);
}

TEST(SceneBuilder, ThreeDFencesAreTriangles) {
  const RunData run = read_run(fixture_dir("render_fixture_3d").string());
  SceneDef def;
  def.grid = true;
  const Scene s = build_scene(run, 0, def);
  EXPECT_EQ(s.dim, 3);
  EXPECT_EQ(s.obstacle_triangles.size(), 12u);
  EXPECT_TRUE(s.obstacle_rings.empty());
  EXPECT_FALSE(s.triangles.empty());  // fence faces
  EXPECT_GT(count_color(s.lines, def.palette.grid), 4);
  EXPECT_GT(count_color(s.lines, def.palette.frontier_fence), 0);
  ASSERT_EQ(s.markers.size(), 1u);
  EXPECT_EQ(s.markers[0].c, (P3{8, 9, 7}));
  // Tetrahedra faces only on request.
  SceneDef tet = def;
  tet.tetrahedra = true;
  EXPECT_GT(build_scene(run, 0, tet).triangles.size(), s.triangles.size());
}

}  // namespace
}  // namespace ripsnav::render
