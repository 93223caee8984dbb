#include "coordination/planner/planner.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <omp.h>

#include "coordination/mission/placement.hpp"
#include "coordination/mission/world_env.hpp"
#include "geometry/predicates.hpp"
#include "maps/generators.hpp"
#include "geometry/rng.hpp"
#include "tests/coordination/test_env.hpp"
#include "topology/graph.hpp"
#include "topology/rips.hpp"

namespace ripsnav {
namespace {

template <int D>
std::vector<Vec<D>> apply(std::vector<Vec<D>> pos, const StepPlan<D>& plan) {
  for (const auto& mv : plan.moves) pos[static_cast<std::size_t>(mv.robot)] = mv.to;
  return pos;
}

template <int D>
int comm_components(std::span<const Vec<D>> pos, double R) {
  const auto cx = RipsComplex<D>::build(pos, R);
  std::vector<int> label;
  return connected_components(CsrGraph::from_edges(static_cast<int>(pos.size()), cx.edges()), label);
}

// Every move keeps >= 2r from every other body at its moment of the sequential push.
template <int D>
bool push_is_body_safe(std::vector<Vec<D>> pos, const StepPlan<D>& plan, double r) {
  for (const auto& mv : plan.moves) {
    for (std::size_t k = 0; k < pos.size(); ++k) {
      if (static_cast<int>(k) == mv.robot) continue;
      if (compare_point_segment_distance<D>(pos[k], mv.from, mv.to, 2 * r) == Sign::Negative)
        return false;
    }
    pos[static_cast<std::size_t>(mv.robot)] = mv.to;
  }
  return true;
}

PlannerDef def2() {
  PlannerDef d;
  d.R = 10;
  d.delta = 1.5;
  return d;
}

TEST(Planner, ChainMovesTailIntoFrontierHeadFirst) {
  test::FreeBox<2> env(100, 1.0);
  const std::vector<Vec2> pos{{0, 0}, {0, 8}, {0, 16}};
  auto h = make_euclidean<2>(Vec2(0, 80));
  Planner<2> planner(def2(), RobotDef{}, env);
  planner.set_heuristic(h.get());
  const auto plan = planner.plan(pos);
  ASSERT_EQ(plan.status, PlanStatus::Moved);
  // A path graph has no triangles: every edge is a fence, the best node lies above robot 2.
  EXPECT_EQ(plan.kind, FrontierKind::Fence);
  EXPECT_EQ(plan.tail, 0);
  // Both fence robots see the node; robot 0 hangs below robot 1, so 1 is the head.
  ASSERT_EQ(plan.path, (std::vector<int>{0, 1}));
  ASSERT_EQ(plan.moves.size(), 2u);
  EXPECT_EQ(plan.moves[0].robot, 1);
  EXPECT_EQ(plan.moves[0].to, plan.frontier);
  EXPECT_EQ(plan.moves[1].robot, 0);
  EXPECT_EQ(plan.moves[1].to, pos[1]);
  // The frontier is a virtual node of fence {1,2} at R - delta from both.
  EXPECT_EQ(plan.simplex, (std::vector<int>{1, 2}));
  EXPECT_NEAR((plan.frontier - pos[1]).norm(), 8.5, 1e-9);
  EXPECT_NEAR((plan.frontier - pos[2]).norm(), 8.5, 1e-9);
}

TEST(Planner, SamePlanTwice) {
  test::FreeBox<2> env(200, 1.0);
  Rng rng(7);
  std::vector<Vec2> pos;
  for (int i = 0; i < 30; ++i) pos.push_back(Vec2(6.0 * (i % 6) + rng.uniform(0, 1), 6.0 * (i / 6)));
  auto h = make_euclidean<2>(Vec2(100, 150));
  Planner<2> a(def2(), RobotDef{}, env), b(def2(), RobotDef{}, env);
  a.set_heuristic(h.get());
  b.set_heuristic(h.get());
  const auto pa = a.plan(pos), pb = b.plan(pos);
  ASSERT_EQ(pa.status, PlanStatus::Moved);
  EXPECT_EQ(pa.key, pb.key);
  EXPECT_EQ(pa.path, pb.path);
  EXPECT_EQ(pa.frontier, pb.frontier);
}

// Thesis Fig. 4.4: the robot farthest from the goal is a cut vertex (the bottom of a V whose arms
// reach toward the goal). Removing it as the tail splits the team; the BFS-deepest leaf does not.
TEST(Planner, NaiveTailDisconnectsWhereDeepestDoesNot) {
  test::FreeBox<2> env(200, 1.0);
  const std::vector<Vec2> pos{{-11.2, 11.2}, {-5.6, 5.6}, {0, 0}, {5.6, 5.6}, {11.2, 11.2}};
  auto h = make_euclidean<2>(Vec2(-20, 100));
  ASSERT_EQ(comm_components<2>(pos, 10), 1);

  PlannerDef naive = def2();
  naive.tail = TailRule::Naive;
  Planner<2> pn(naive, RobotDef{}, env);
  pn.set_heuristic(h.get());
  const auto plan_n = pn.plan(pos);
  ASSERT_EQ(plan_n.status, PlanStatus::Moved);
  EXPECT_EQ(plan_n.tail, 2);
  EXPECT_GT(comm_components<2>(apply(pos, plan_n), 10), 1);

  Planner<2> pd(def2(), RobotDef{}, env);
  pd.set_heuristic(h.get());
  const auto plan_d = pd.plan(pos);
  ASSERT_EQ(plan_d.status, PlanStatus::Moved);
  EXPECT_EQ(plan_d.tail, 4);
  EXPECT_EQ(comm_components<2>(apply(pos, plan_d), 10), 1);
}

// Robots 0 and 1 see each other (robot 2's centre is 1.5 > r from the sight line), but a body
// moving from 0 to 1 passes robot 2 closer than 2r: that move must never be planned.
TEST(Planner, NeverSweepsWithinTwoRadiiOfABody) {
  test::FreeBox<2> env(200, 1.0);
  const std::vector<Vec2> pos{{0, 0}, {0, 8}, {1.5, 4}, {0, 16}};
  auto h = make_euclidean<2>(Vec2(0, 100));
  Planner<2> planner(def2(), RobotDef{}, env);
  planner.set_heuristic(h.get());
  const auto plan = planner.plan(pos);
  ASSERT_EQ(plan.status, PlanStatus::Moved);
  EXPECT_TRUE(push_is_body_safe<2>(pos, plan, 1.0));
  for (const auto& mv : plan.moves) EXPECT_FALSE(mv.robot == 0 && mv.to == pos[1]);
}

TEST(Planner, RandomStepsKeepConnectivityAndBodies2D) {
  test::FreeBox<2> env(300, 1.0);
  auto h = make_euclidean<2>(Vec2(150, 250));
  for (std::uint64_t seed = 1; seed <= 4; ++seed) {
    Rng rng(seed);
    std::vector<Vec2> pos;
    while (pos.size() < 25) {
      const Vec2 p(rng.uniform(-20, 20), rng.uniform(-20, 20));
      bool ok = true;
      for (const auto& q : pos) ok = ok && (p - q).norm() > 2.5;
      if (ok) pos.push_back(p);
    }
    if (comm_components<2>(pos, 10) != 1) continue;
    Planner<2> planner(def2(), RobotDef{}, env);
    planner.set_heuristic(h.get());
    for (int s = 0; s < 40; ++s) {
      const auto plan = planner.plan(pos);
      if (plan.status != PlanStatus::Moved) break;
      ASSERT_TRUE(push_is_body_safe<2>(pos, plan, 1.0)) << "seed " << seed << " step " << s;
      pos = apply(pos, plan);
      ASSERT_EQ(comm_components<2>(pos, 10), 1) << "seed " << seed << " step " << s;
    }
  }
}

TEST(Planner, ThreeDimensionalTetrahedronMoves) {
  test::FreeBox<3> env(100, 1.0);
  const double s = 8.0;
  const std::vector<Vec3> pos{{0, 0, 0}, {s, 0, 0}, {s / 2, s * std::sqrt(3.0) / 2, 0},
                              {s / 2, s * std::sqrt(3.0) / 6, s * std::sqrt(2.0 / 3.0)}};
  auto h = make_euclidean<3>(Vec3(4, 3, 80));
  Planner<3> planner(def2(), RobotDef{}, env);
  planner.set_heuristic(h.get());
  const auto plan = planner.plan(pos);
  ASSERT_EQ(plan.status, PlanStatus::Moved);
  EXPECT_EQ(plan.kind, FrontierKind::Fence);
  EXPECT_EQ(plan.simplex.size(), 3u);
  EXPECT_TRUE(push_is_body_safe<3>(pos, plan, 1.0));
}

// At the goal every leaf is closer than any frontier: the planner reports a fixed point.
TEST(Planner, FixedPointWhenNoLeafProgresses) {
  test::FreeBox<2> env(100, 1.0);
  const std::vector<Vec2> pos{{0, 0}};
  auto h = make_euclidean<2>(Vec2(0, 0));
  Planner<2> planner(def2(), RobotDef{}, env);
  planner.set_heuristic(h.get());
  EXPECT_EQ(planner.plan(pos).status, PlanStatus::FixedPoint);
}


// Two chains leave a junction J1 = (-4, 0), J2 = (4, 0) straight towards a far goal; a box lies
// 0.5 below the segment J1-J2, so it is a sensing edge (sight clear) but not motion-clear. Each
// chain's only non-cut robot is its top end, the root of every tree that could lift it: no
// candidate progresses. The fence node of {J1, J2} is seen by both along swept-clear lines: the
// bridge pass pushes one chain one hop back into it, and the motion-clear graph becomes one.
TEST(Planner, BridgeJoinsMotionComponentsAtAFixedPoint) {
  const World2 world = World2::create(Aabb2{{-50, -50}, {50, 1050}},
                                      {Polygon{{{-2, -5}, {2, -5}, {2, -0.5}, {-2, -0.5}}, {}}}, "test");
  WorldEnvironment<2> env(world, 1.0, 10.0);
  const std::vector<Vec2> pos{{-4, 0}, {-10, 6}, {-10, 14.5}, {-10, 23},   // J1, a1, a2, X
                              {4, 0},  {10, 6},  {10, 14.5},  {10, 23}};   // J2, b1, b2, E
  auto h = make_euclidean<2>(Vec2(0, 1000));
  PlannerDef off = def2();
  off.bridge_components = false;
  Planner<2> without(off, RobotDef{}, env);
  without.set_heuristic(h.get());
  const auto stuck = without.plan(pos, true);
  EXPECT_EQ(stuck.status, PlanStatus::FixedPoint);
  EXPECT_EQ(stuck.motion_components, 2);

  Planner<2> planner(def2(), RobotDef{}, env);
  planner.set_heuristic(h.get());
  const auto plan = planner.plan(pos);
  ASSERT_EQ(plan.status, PlanStatus::Moved);
  EXPECT_TRUE(plan.bridge);
  EXPECT_EQ(plan.kind, FrontierKind::Fence);
  EXPECT_EQ(plan.simplex, (std::vector<int>{0, 4}));
  EXPECT_EQ(plan.tail, 3);  // X and E tie on heuristic and depth; the smaller id
  EXPECT_EQ(plan.path, (std::vector<int>{3, 2, 1, 0}));
  EXPECT_TRUE(push_is_body_safe<2>(pos, plan, 1.0));
  const auto next = apply<2>(pos, plan);
  EXPECT_EQ(comm_components<2>(next, 10), 1);
  Planner<2> fresh(def2(), RobotDef{}, env);
  fresh.set_heuristic(h.get());
  EXPECT_EQ(fresh.plan(next).motion_components, 1);
}

// The planner reuses last step's edge facts, fences and complex (incremental sense). A planner
// kept across a mission must decide exactly what a fresh planner decides on the same positions.
template <int D>
// Returns the steps planned on a degenerate frontier (their candidates are kept across steps too).
int expect_incremental_equals_fresh(const char* map, std::uint64_t seed, int robots, int steps,
                                    std::uint64_t placement = 0, int pushes = 1) {
  const Generated<D> g = [&] {
    if constexpr (D == 2) return generate2(GeneratorDef{map, seed, 1.0});
    else return generate3(GeneratorDef{map, seed, 1.0});
  }();
  WorldEnvironment<D> env(g.world, g.r, g.R);
  const RobotDef robot{g.r, 1.0};
  PlacementDef pd;
  pd.count = robots;
  pd.seed = placement != 0 ? placement : seed;
  std::vector<Vec<D>> pos = place_robots<D>(pd, g.start, g.R, robot, env);
  PlannerDef def;
  def.R = g.R;
  def.delta = std::max(g.r, 0.15 * g.R);
  def.max_pushes = pushes;
  const auto h = make_geodesic<D>(env, g.goal, {}, g.r);
  Planner<D> kept(def, robot, env);
  kept.set_heuristic(h.get());
  int moved_steps = 0, degenerate_steps = 0;
  for (int s = 0; s < steps; ++s) {
    SCOPED_TRACE(s);
    Planner<D> fresh(def, robot, env);
    fresh.set_heuristic(h.get());
    const StepPlan<D> a = kept.plan(pos, true);
    const StepPlan<D> b = fresh.plan(pos, true);
    const bool same_graphs = kept.sensing_edges() == fresh.sensing_edges() &&
                             kept.motion_edges() == fresh.motion_edges() &&
                             kept.push_edges() == fresh.push_edges() &&
                             kept.complex().edges() == fresh.complex().edges() &&
                             kept.complex().triangles() == fresh.complex().triangles();
    EXPECT_TRUE(same_graphs);
    if (!same_graphs) return degenerate_steps;
    EXPECT_EQ(a.status, b.status);
    if (a.status != b.status) return degenerate_steps;
    EXPECT_EQ(a.num_fences, b.num_fences);
    EXPECT_EQ(a.records.size(), b.records.size());
    if (a.records.size() != b.records.size()) return degenerate_steps;
    for (std::size_t k = 0; k < a.records.size(); ++k) {
      EXPECT_EQ(a.records[k].key, b.records[k].key);
      EXPECT_EQ(a.records[k].reason, b.records[k].reason);
    }
    EXPECT_EQ(a.tail, b.tail);
    EXPECT_EQ(a.path, b.path);
    EXPECT_EQ(a.moves.size(), b.moves.size());
    if (a.path != b.path || a.moves.size() != b.moves.size()) return degenerate_steps;
    for (std::size_t k = 0; k < a.moves.size(); ++k) EXPECT_EQ(a.moves[k].to, b.moves[k].to);
    if (a.status != PlanStatus::Moved) break;
    ++moved_steps;
    degenerate_steps += a.kind != FrontierKind::Fence;
    pos = apply(pos, a);
  }
  EXPECT_GT(moved_steps, steps / 2);
  return degenerate_steps;
}

TEST(Planner, IncrementalSenseEqualsFresh2D) {
  // Long enough to pass the corridor: degenerate steps reuse the kept vertex candidates.
  EXPECT_GT(expect_incremental_equals_fresh<2>("thesis-dense", 2, 35, 160), 3);
  expect_incremental_equals_fresh<2>("thesis-sparse", 3, 60, 60);
  // Found by the decentralized differential test: an edge that regains sight (a body moved off
  // it) once reused a swept clearance that had never been computed.
  expect_incremental_equals_fresh<2>("thesis-sparse", 3, 60, 20, 283);
  // Several pushes per step: facts kept across steps follow the places of whole chains.
  expect_incremental_equals_fresh<2>("thesis-sparse", 3, 100, 40, 0, 0);
}

// An unrecorded plan rejects a candidate whose viewers all have a blocked move to the node
// without growing its trees; a recorded plan grows them to name the reason. Both must choose the
// same pushes. A packed team with several pushes per step makes such candidates common.
// 60 robots packed at thesis-dense's start, several pushes per step, geodesic.
struct PackedTeam {
  Generated<2> g = generate2(GeneratorDef{"thesis-dense", 1, 1.0});
  WorldEnvironment<2> env{g.world, g.r, g.R};
  RobotDef robot{g.r, 1.0};
  std::vector<Vec2> start;
  PlannerDef def;
  std::unique_ptr<GoalHeuristic<2>> h = make_geodesic<2>(env, g.goal, {}, g.r);
  PackedTeam() {
    PlacementDef pd;
    pd.count = 60;
    pd.seed = 1;
    start = place_robots<2>(pd, g.start, g.R, robot, env);
    def.R = g.R;
    def.delta = std::max(g.r, 0.15 * g.R);
    def.max_pushes = 0;
  }
};

TEST(Planner, UnrecordedPlanEqualsRecordedPlan) {
  PackedTeam t;
  WorldEnvironment<2>& env = t.env;
  const RobotDef& robot = t.robot;
  const PlannerDef& def = t.def;
  const auto& h = t.h;
  std::vector<Vec2> pos = t.start;
  Planner<2> quiet(def, robot, env), recorded(def, robot, env);
  quiet.set_heuristic(h.get());
  recorded.set_heuristic(h.get());
  long skipped = 0, after_failed_tree = 0;
  for (int s = 0; s < 60; ++s) {
    SCOPED_TRACE(s);
    const StepPlan<2> a = quiet.plan(pos, false);
    const StepPlan<2> b = recorded.plan(pos, true);
    ASSERT_EQ(a.status, b.status);
    EXPECT_EQ(b.trees_skipped, 0);
    skipped += a.trees_skipped;
    ASSERT_EQ(a.moves.size(), b.moves.size());
    for (std::size_t k = 0; k < a.moves.size(); ++k) {
      EXPECT_EQ(a.moves[k].robot, b.moves[k].robot);
      EXPECT_EQ(a.moves[k].to, b.moves[k].to);
      EXPECT_EQ(a.moves[k].push, b.moves[k].push);
    }
    // Winners after a failed tree of the same push and kind: the quiet plan searched those
    // trees in batches of several and committed a later slot.
    for (std::size_t k = 1; k < b.records.size(); ++k) {
      const auto& r = b.records[k];
      if (r.reason != Reject::None) continue;
      for (std::size_t q = k; q-- > 0;) {
        const auto& e = b.records[q];
        if (e.push != r.push || e.kind != r.kind) break;
        if (e.reason == Reject::PushBlocked) {
          ++after_failed_tree;
          break;
        }
      }
    }
    if (a.status != PlanStatus::Moved) break;
    pos = apply(pos, a);
  }
  EXPECT_GT(skipped, 0);
  EXPECT_GT(after_failed_tree, 5);
}

// The quiet plan's batched tree searches run concurrently: the same pushes and the same counts
// with 1 and 2 threads, with the default candidate cap and with a cap that cuts batches.
TEST(Planner, SamePlansAtAnyThreadCount) {
  PackedTeam team;
  const int saved = omp_get_max_threads();
  for (const int cap : {64, 3}) {
    SCOPED_TRACE(cap);
    PlannerDef def = team.def;
    def.max_candidates = cap;
    std::vector<std::vector<StepPlan<2>>> runs;
    for (const int t : {1, 2}) {
      omp_set_num_threads(t);
      Planner<2> planner(def, team.robot, team.env);
      planner.set_heuristic(team.h.get());
      std::vector<Vec2> pos = team.start;
      runs.emplace_back();
      for (int s = 0; s < 40; ++s) {
        runs.back().push_back(planner.plan(pos, false));
        if (runs.back().back().status != PlanStatus::Moved) break;
        pos = ripsnav::apply(pos, runs.back().back());
      }
    }
    omp_set_num_threads(saved);
    ASSERT_EQ(runs[0].size(), runs[1].size());
    long trees = 0;
    for (std::size_t s = 0; s < runs[0].size(); ++s) {
      const StepPlan<2>& a = runs[0][s];
      const StepPlan<2>& b = runs[1][s];
      ASSERT_EQ(a.status, b.status) << s;
      EXPECT_EQ(a.candidates_examined, b.candidates_examined) << s;
      EXPECT_EQ(a.trees_skipped, b.trees_skipped) << s;
      EXPECT_EQ(a.later.size(), b.later.size()) << s;
      ASSERT_EQ(a.moves.size(), b.moves.size()) << s;
      for (std::size_t k = 0; k < a.moves.size(); ++k) {
        EXPECT_EQ(a.moves[k].robot, b.moves[k].robot);
        EXPECT_EQ(a.moves[k].to, b.moves[k].to);
      }
      trees += a.trees_skipped;
    }
    EXPECT_GT(runs[0].size(), 10u);
    EXPECT_GT(trees, 0);
  }
}

// While another thread works beside it (share_cores_with, a flag that reads true), the planner
// runs its loops with one thread fewer and restores the count after each plan; its plans are
// those of a planner without the flag. With 2 threads, the flag goes back to false mid-mission.
TEST(Planner, SharingCoresKeepsPlansAndRestoresTheThreadCount) {
  PackedTeam team;
  const int saved = omp_get_max_threads();
  omp_set_num_threads(2);
  Planner<2> alone(team.def, team.robot, team.env), beside(team.def, team.robot, team.env);
  alone.set_heuristic(team.h.get());
  beside.set_heuristic(team.h.get());
  std::atomic<bool> busy{true};
  beside.share_cores_with(&busy);
  std::vector<Vec2> pos = team.start;
  int moved = 0;
  for (int s = 0; s < 30; ++s) {
    if (s == 15) busy.store(false);
    const StepPlan<2> a = alone.plan(pos, false);
    const StepPlan<2> b = beside.plan(pos, false);
    EXPECT_EQ(omp_get_max_threads(), 2) << s;
    ASSERT_EQ(a.status, b.status) << s;
    EXPECT_EQ(a.candidates_examined, b.candidates_examined) << s;
    ASSERT_EQ(a.moves.size(), b.moves.size()) << s;
    for (std::size_t k = 0; k < a.moves.size(); ++k) {
      EXPECT_EQ(a.moves[k].robot, b.moves[k].robot) << s;
      EXPECT_EQ(a.moves[k].to, b.moves[k].to) << s;
    }
    if (a.status != PlanStatus::Moved) break;
    ++moved;
    pos = ripsnav::apply(pos, a);
  }
  beside.share_cores_with(nullptr);
  omp_set_num_threads(saved);
  EXPECT_GT(moved, 15);
}

TEST(Planner, IncrementalSenseEqualsFresh3D) {
  EXPECT_GE(expect_incremental_equals_fresh<3>("3d-window", 1, 30, 60), 0);
  expect_incremental_equals_fresh<3>("3d-window", 1, 40, 30, 0, 0);
}

}  // namespace
}  // namespace ripsnav
