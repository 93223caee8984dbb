// The passage pass (README, "Passage"): at a would-be fixed point every robot proposes points of
// its geodesic descent path within R - delta.
#include <gtest/gtest.h>

#include "coordination/mission/world_env.hpp"
#include "coordination/planner/planner.hpp"
#include "tests/coordination/test_env.hpp"

namespace ripsnav {
namespace {

PlannerDef def2() {
  PlannerDef d;
  d.R = 10;
  d.delta = 1.5;
  return d;
}

// An L-shaped corridor 3 wide (r = 1: body centres in a strip 1 wide): along x for y in
// [10, 13], x in [0, 20], then up for x in [17, 20]. The goal is at the top of the vertical leg.
World2 l_corridor() {
  return World2::create(Aabb2{{0, 0}, {20, 40}},
                        {Polygon{{{0, 0}, {20, 0}, {20, 10}, {0, 10}}, {}},
                         Polygon{{{0, 13}, {17, 13}, {17, 40}, {0, 40}}, {}}},
                        "l-corridor");
}

// The euclidean field's path is the straight segment to the goal: one point per step up to
// exactly `length`.
TEST(Passage, EuclideanPathIsTheSegment) {
  const auto h = make_euclidean<2>(Vec2(0, 100));
  const std::vector<Vec2> pts = h->descent_path(Vec2(0, 0), 8.5, 0.5);
  ASSERT_EQ(pts.size(), 17u);
  for (std::size_t k = 0; k < pts.size(); ++k) {
    EXPECT_NEAR(pts[k].x(), 0.0, 1e-12);
    EXPECT_NEAR(pts[k].y(), 0.5 * static_cast<double>(k + 1), 1e-9);
  }
}

// The geodesic path follows the corridor round the corner, and each node is followed by its
// centred twin: body-fitting grid nodes (spacing 0.25 here) within Euclidean 8.5, no point
// twice. Up the vertical leg (x in [17, 20], centres in [18, 19]) the shortest path hugs the
// inner edge x = 18 (clearance exactly r), its twins lie on the leg's axis x = 18.5 (1.5).
TEST(Passage, GeodesicPathTurnsTheCornerWithCentredTwins) {
  const World2 world = l_corridor();
  WorldEnvironment<2> env(world, 1.0, 10.0);
  const auto h = make_geodesic<2>(env, Vec2(18.5, 38), {}, 1.0);
  const Vec2 p(14, 11.5);
  const std::vector<Vec2> pts = h->descent_path(p, 8.5, 0.5);
  ASSERT_GE(pts.size(), 24u);
  int edge = 0, axis = 0;
  for (std::size_t k = 0; k < pts.size(); ++k) {
    const Vec2& q = pts[k];
    EXPECT_TRUE(env.body_fits(q)) << q.transpose();
    EXPECT_LE((q - p).norm(), 8.5);
    EXPECT_LT(h->value(q), h->value(p));
    for (std::size_t j = 0; j < k; ++j) EXPECT_NE(pts[j], q);
    if (q.y() < 13) continue;
    if (q.x() == 18.0) {
      ++edge;
      EXPECT_DOUBLE_EQ(env.clearance(q), 1.0) << q.transpose();
    } else {
      EXPECT_EQ(q.x(), 18.5) << q.transpose();
      EXPECT_DOUBLE_EQ(env.clearance(q), 1.5) << q.transpose();
      ++axis;
    }
  }
  EXPECT_GE(edge, 10);
  EXPECT_GE(axis, 10);
  EXPECT_GE(pts.back().y(), 18.0);  // up the vertical leg
  // The same doubles every time (agents generate their own and must agree).
  EXPECT_EQ(h->descent_path(p, 8.5, 0.5), pts);
}

// Three robots on the corridor's axis short of the turn. Every point at R - delta (or half of
// it) from a robot is in a wall, on another body, out of sight round the corner or behind the
// team: without the passage pass the step is a fixed point. With it the front robot's path
// point just before the corner wins (the farthest one it sees with clearance r), and the chain
// follows it: tail 0, path 0 -> 1 -> 2. The winner is a centred twin, on the vertical leg's axis:
// it sees further round the corner than the path nodes on the inner edge.
TEST(Passage, CornerStepWhereRingsFail) {
  const World2 world = l_corridor();
  WorldEnvironment<2> env(world, 1.0, 10.0);
  const auto h = make_geodesic<2>(env, Vec2(18.5, 38), {}, 1.0);
  const std::vector<Vec2> pos{{8, 11.5}, {12, 11.5}, {16, 11.5}};
  PlannerDef off = def2();
  off.passage_candidates = false;
  Planner<2> without(off, RobotDef{}, env);
  without.set_heuristic(h.get());
  const StepPlan<2> stuck = without.plan(pos, true);
  EXPECT_EQ(stuck.status, PlanStatus::FixedPoint);
  EXPECT_FALSE(stuck.passage);

  Planner<2> planner(def2(), RobotDef{}, env);
  planner.set_heuristic(h.get());
  const StepPlan<2> plan = planner.plan(pos, true);
  ASSERT_EQ(plan.status, PlanStatus::Moved);
  EXPECT_TRUE(plan.passage);
  EXPECT_EQ(plan.kind, FrontierKind::Passage);
  EXPECT_EQ(plan.key.kind, 2);
  EXPECT_EQ(plan.simplex, (std::vector<int>{2}));
  EXPECT_EQ(plan.tail, 0);
  EXPECT_EQ(plan.path, (std::vector<int>{0, 1, 2}));
  // Nearer than R - delta and in sight of robot 2 with clearance r.
  const Vec2 f = plan.frontier;
  EXPECT_LT((f - pos[2]).norm(), 8.5);
  EXPECT_TRUE(env.swept_clear(pos[2], f));
  // By hand: from (16, 11.5) the line to the twin (18.5, 12.5) keeps 2.75 / sqrt(7.25) = 1.021
  // from the inner corner (17, 13); the next twin up, (18.5, 13), only 2.25 / sqrt(8.5) = 0.772,
  // and the path node (18, 12.5) 0.894. The path node (18, 12.25) is in sight too but has the
  // larger value (25.91 against 25.5): the farthest point in sight wins.
  EXPECT_EQ(f, Vec2(18.5, 12.5));
  EXPECT_FALSE(env.swept_clear(pos[2], Vec2(18.5, 13)));
  EXPECT_FALSE(env.swept_clear(pos[2], Vec2(18, 12.5)));
  EXPECT_TRUE(env.swept_clear(pos[2], Vec2(18, 12.25)));
  EXPECT_LT(h->value(f), h->value(Vec2(18, 12.25)));
  // It is the least-valued passage candidate that passed: every recorded passage candidate with
  // a smaller key was rejected.
  for (const auto& rec : plan.records) {
    if (rec.kind == FrontierKind::Passage && rec.key < plan.key) {
      EXPECT_NE(rec.reason, Reject::None);
    }
  }
  // The moves: head into the node, then each robot into its parent's old place.
  ASSERT_EQ(plan.moves.size(), 3u);
  EXPECT_EQ(plan.moves[0].to, f);
  EXPECT_EQ(plan.moves[1].to, pos[2]);
  EXPECT_EQ(plan.moves[2].to, pos[1]);
}

// The pass only runs at a would-be fixed point: a step the other kinds decide is unchanged.
TEST(Passage, NotRunWhenAnotherKindMoves) {
  test::FreeBox<2> env(100, 1.0);
  const std::vector<Vec2> pos{{0, 0}, {0, 8}, {0, 16}};
  auto h = make_euclidean<2>(Vec2(0, 80));
  Planner<2> planner(def2(), RobotDef{}, env);
  planner.set_heuristic(h.get());
  const StepPlan<2> plan = planner.plan(pos);
  ASSERT_EQ(plan.status, PlanStatus::Moved);
  EXPECT_EQ(plan.kind, FrontierKind::Fence);
  EXPECT_FALSE(plan.passage);
}

}  // namespace
}  // namespace ripsnav
