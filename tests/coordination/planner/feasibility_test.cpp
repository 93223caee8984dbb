#include "coordination/planner/feasibility.hpp"

#include <gtest/gtest.h>

#include <algorithm>

#include "geometry/rng.hpp"

#include "tests/coordination/test_env.hpp"

namespace ripsnav::planner_detail {
namespace {

// Robots 0 (0,0), 1 (6,0), 2 (0,3) in an open box, r = 1, R = 10; sensing edges 0-1 and 0-2.
struct Scene {
  PlannerDef def;
  RobotDef robot{1.0, 1.0};
  test::FreeBox<2> env{50, 1.0};
  std::unique_ptr<GoalHeuristic<2>> h = make_euclidean<2>(Vec<2>(0, 100));
  std::vector<Vec<2>> pos{Vec<2>(0, 0), Vec<2>(6, 0), Vec<2>(0, 3)};
  std::vector<std::array<int, 2>> edges{{0, 1}, {0, 2}};
  CsrGraph sensing = CsrGraph::from_edges(3, edges);
  Feasibility<2> kept;
  Scene() {
    kept.note_moves(std::vector<std::uint8_t>(3, 1), false);
    kept.bodies.build(pos, def.R);
    index(sensing);
  }
  // feasible() takes the sensing segments from the index of the graph it is given.
  void index(const CsrGraph& g) { kept.index_sensing(pos, g, robot.radius, def.R); }
  StepView<2> view() { return {def, robot, env, *h, pos}; }
  // Robot k's position changes; flagged: the next plan number sees it moved.
  void move(int k, const Vec<2>& to, bool flagged) {
    pos[static_cast<std::size_t>(k)] = to;
    std::vector<std::uint8_t> moved(3, 0);
    moved[static_cast<std::size_t>(k)] = flagged ? 1 : 0;
    kept.note_moves(moved, true);
    kept.bodies.build(pos, def.R);
    index(sensing);
  }
};

Candidate<2> at(const Vec<2>& p, std::array<int, 3> simplex) {
  Candidate<2> c{};
  c.kind = FrontierKind::Degenerate0;
  c.p = p;
  c.key.simplex = simplex;
  return c;
}

TEST(PlannerFeasibility, EachRejectWithWhatDecidedIt) {
  Scene s;
  std::vector<int> viewers;
  Blocked by;
  EXPECT_EQ(s.kept.feasible(s.view(), s.sensing, at(Vec<2>(60, 0), {0, -1, -1}), viewers, &by),
            Reject::Obstacle);
  by = {};
  EXPECT_EQ(s.kept.feasible(s.view(), s.sensing, at(Vec<2>(7, 1), {1, -1, -1}), viewers, &by),
            Reject::BodyOverlap);
  EXPECT_EQ(by.a, 1);
  by = {};
  // 0.5 from segment 0-1, more than 2r from every body.
  EXPECT_EQ(s.kept.feasible(s.view(), s.sensing, at(Vec<2>(3, -0.5), {0, -1, -1}), viewers, &by),
            Reject::CutsSensingEdge);
  EXPECT_EQ(std::min(by.a, by.b), 0);
  EXPECT_EQ(std::max(by.a, by.b), 1);
  // Robot 2 sits on the line from robot 0 to the node.
  EXPECT_EQ(s.kept.feasible(s.view(), s.sensing, at(Vec<2>(0, 6), {0, -1, -1}), viewers),
            Reject::NotVisible);
  EXPECT_EQ(s.kept.feasible(s.view(), s.sensing, at(Vec<2>(3, 5), {0, 1, -1}), viewers),
            Reject::None);
  EXPECT_EQ(viewers, (std::vector<int>{0, 1}));
}

TEST(PlannerFeasibility, KeptBodyVerdictStandsUntilTheBodyMoves) {
  Scene s;
  s.kept.forget_all(1);
  s.kept.forget(0, 1);
  const Candidate<2> c = at(Vec<2>(7, 1), {1, -1, -1});
  std::vector<int> viewers;
  EXPECT_FALSE(s.kept.known_rejected(0, 0));
  EXPECT_EQ(s.kept.feasible_vertex(s.view(), s.sensing, c, 0, 0, viewers), Reject::BodyOverlap);
  EXPECT_TRUE(s.kept.known_rejected(0, 0));
  // Robot 1 leaves unflagged: the kept verdict is reused, not recomputed.
  const CsrGraph only_02 = CsrGraph::from_edges(3, std::vector<std::array<int, 2>>{{0, 2}});
  s.move(1, Vec<2>(20, 0), false);
  s.index(only_02);
  EXPECT_EQ(s.kept.feasible_vertex(s.view(), only_02, c, 0, 0, viewers), Reject::BodyOverlap);
  // Flagged as moved: recomputed, and the node is fine now.
  s.move(1, Vec<2>(20, 0), true);
  s.index(only_02);
  EXPECT_FALSE(s.kept.known_rejected(0, 0));
  EXPECT_EQ(s.kept.feasible_vertex(s.view(), only_02, c, 0, 0, viewers), Reject::None);
  EXPECT_EQ(viewers, (std::vector<int>{1}));
  EXPECT_EQ(s.kept.deg_blocked[0][0].reason, Reject::None);
}

// The scene's one kept vertex candidate, 0.5 from segment 0-1 and more than 2r from every body,
// after its first test: kept as cut by the sensing edge 0-1.
Candidate<2> cut_by_01(Scene& s) {
  s.kept.forget_all(1);
  s.kept.forget(0, 1);
  const Candidate<2> c = at(Vec<2>(3, -0.5), {0, -1, -1});
  std::vector<int> viewers;
  EXPECT_EQ(s.kept.feasible_vertex(s.view(), s.sensing, c, 0, 0, viewers), Reject::CutsSensingEdge);
  return c;
}

TEST(PlannerFeasibility, KeptEdgeVerdictNeedsUnmovedEndsAndTheEdge) {
  Scene s;
  const Candidate<2> c = cut_by_01(s);
  std::vector<int> viewers;
  // feasible_vertex() looks again (a close body would change the reason); a stream passes over it
  // while 0-1 is an edge of the indexed graph and neither end moved.
  EXPECT_FALSE(s.kept.known_blocked(s.kept.deg_blocked[0][0]));
  EXPECT_TRUE(s.kept.known_rejected(0, 0));
  // Robot 1 leaves unflagged and 0-1 is still a sensing edge: the verdict is reused (a fresh test
  // on these positions finds the node fine).
  s.move(1, Vec<2>(6, 10), false);
  EXPECT_EQ(s.kept.feasible_vertex(s.view(), s.sensing, c, 0, 0, viewers), Reject::CutsSensingEdge);
  EXPECT_EQ(s.kept.feasible(s.view(), s.sensing, c, viewers), Reject::None);
  // No longer a sensing edge: recomputed.
  const CsrGraph only_02 = CsrGraph::from_edges(3, std::vector<std::array<int, 2>>{{0, 2}});
  s.index(only_02);
  EXPECT_FALSE(s.kept.known_rejected(0, 0));
  EXPECT_EQ(s.kept.feasible_vertex(s.view(), only_02, c, 0, 0, viewers), Reject::None);
  EXPECT_EQ(viewers, (std::vector<int>{0}));
}

TEST(PlannerFeasibility, KeptEdgeVerdictLapsesWhenAnEndMoves) {
  Scene s;
  const Candidate<2> c = cut_by_01(s);
  std::vector<int> viewers;
  EXPECT_TRUE(s.kept.known_rejected(0, 0));
  s.move(1, Vec<2>(6, 10), true);  // 0-1 is still in the graph given, but robot 1 moved
  EXPECT_FALSE(s.kept.known_rejected(0, 0));
  EXPECT_EQ(s.kept.feasible_vertex(s.view(), s.sensing, c, 0, 0, viewers), Reject::None);
}

TEST(PlannerFeasibility, KeptEdgeVerdictYieldsToACloseBody) {
  Scene s;
  const Candidate<2> c = cut_by_01(s);
  std::vector<int> viewers;
  s.move(2, Vec<2>(3, -2), true);  // within 2r of the node; the edge's ends did not move
  EXPECT_TRUE(s.kept.known_rejected(0, 0));  // rejected either way: only the reason changes
  EXPECT_EQ(s.kept.feasible_vertex(s.view(), s.sensing, c, 0, 0, viewers), Reject::BodyOverlap);
  EXPECT_EQ(s.kept.deg_blocked[0][0].a, 2);
}

// The first tests after index_sensing() scan the robots' edges, later ones use the segment index:
// the same Reject for every candidate of a seeded random team (clustered, so most cut an edge).
TEST(PlannerFeasibility, ScanAndSegmentIndexAgree) {
  PlannerDef def;
  const RobotDef robot{0.5, 1.0};
  test::FreeBox<2> env{60, 0.5};
  const auto h = make_euclidean<2>(Vec<2>(0, 100));
  Rng rng(11);
  std::vector<Vec<2>> pos;
  while (pos.size() < 40) {
    const Vec<2> p(rng.uniform(-15, 15), rng.uniform(-15, 15));
    bool apart = true;
    for (const auto& q : pos) apart = apart && (p - q).norm() > 1.2;
    if (apart) pos.push_back(p);
  }
  std::vector<std::array<int, 2>> edges;
  for (int v = 0; v < 40; ++v)
    for (int w = v + 1; w < 40; ++w)
      if ((pos[v] - pos[w]).norm() <= def.R) edges.push_back({v, w});
  const CsrGraph sensing = CsrGraph::from_edges(40, edges);
  Feasibility<2> scan, indexed;
  for (Feasibility<2>* f : {&scan, &indexed}) {
    f->note_moves(std::vector<std::uint8_t>(40, 1), false);
    f->bodies.build(pos, def.R);
  }
  const StepView<2> view{def, robot, env, *h, pos};
  indexed.index_sensing(pos, sensing, robot.radius, def.R);
  std::vector<int> va, vb;
  int cut = 0;
  for (int k = 0; k < 3000; ++k) {
    const Candidate<2> c = at(Vec<2>(rng.uniform(-17, 17), rng.uniform(-17, 17)),
                              {static_cast<int>(rng.below(40)), -1, -1});
    scan.index_sensing(pos, sensing, robot.radius, def.R);  // fresh: a scan
    const Reject a = scan.feasible(view, sensing, c, va);
    const Reject b = indexed.feasible(view, sensing, c, vb);  // the index after the first few
    ASSERT_EQ(a, b) << k;
    if (a == Reject::None) {
      ASSERT_EQ(va, vb);
    }
    cut += a == Reject::CutsSensingEdge;
  }
  EXPECT_GT(cut, 500);
}

}  // namespace
}  // namespace ripsnav::planner_detail
