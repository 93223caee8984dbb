#include "coordination/planner/feasibility.hpp"

#include <gtest/gtest.h>

#include <algorithm>

#include "coordination/planner/edge_facts.hpp"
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

// n seeded random points in [-half, half]^2, pairwise farther apart than gap.
std::vector<Vec<2>> apart_team(Rng& rng, std::size_t n, double half, double gap) {
  std::vector<Vec<2>> pos;
  while (pos.size() < n) {
    const Vec<2> p(rng.uniform(-half, half), rng.uniform(-half, half));
    bool apart = true;
    for (const auto& q : pos) apart = apart && (p - q).norm() > gap;
    if (apart) pos.push_back(p);
  }
  return pos;
}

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

// Verdicts are about places: a body's or an edge's verdict stands while robots stand where the
// robots that decided it stood, whoever they are now.
TEST(PlannerFeasibility, KeptVerdictsFollowTheirPlaces) {
  Scene s;
  s.kept.forget_all(1);
  s.kept.forget(0, 1);
  const Candidate<2> c = at(Vec<2>(7, 1), {1, -1, -1});
  std::vector<int> viewers;
  EXPECT_EQ(s.kept.feasible_vertex(s.view(), s.sensing, c, 0, 0, viewers), Reject::BodyOverlap);
  EXPECT_EQ(s.kept.deg_blocked[0][0].a, 1);
  // A push: robot 1 leaves (6, 0) and robot 2 takes exactly that place.
  const auto push = [&](std::vector<std::pair<int, Vec<2>>> moves, std::vector<int> origin) {
    std::vector<std::uint8_t> moved(3, 0);
    for (const auto& [k, to] : moves) {
      s.pos[static_cast<std::size_t>(k)] = to;
      moved[static_cast<std::size_t>(k)] = 1;
    }
    s.kept.note_moves(moved, true, origin);
    s.kept.bodies.build(s.pos, s.def.R);
    s.index(s.sensing);
  };
  push({{1, Vec<2>(0, -20)}, {2, Vec<2>(6, 0)}}, {0, -1, 1});
  EXPECT_TRUE(s.kept.known_rejected(0, 0));
  EXPECT_EQ(s.kept.deg_blocked[0][0].a, 2);  // rewritten to who stands there now
  EXPECT_EQ(s.kept.feasible_vertex(s.view(), s.sensing, c, 0, 0, viewers), Reject::BodyOverlap);
  EXPECT_EQ(s.kept.feasible(s.view(), s.sensing, c, viewers), Reject::BodyOverlap);
  // Robot 2 leaves and nobody takes its place: the verdict lapses and the node is fine.
  push({{2, Vec<2>(0, 30)}}, {0, 1, -1});
  EXPECT_FALSE(s.kept.known_rejected(0, 0));
  EXPECT_EQ(s.kept.feasible_vertex(s.view(), s.sensing, c, 0, 0, viewers), Reject::None);
}

// Only one move since a robot arrived is remembered: robot 1 leaves (6, 0) vacated, then leaves
// (0, -20), which robot 2 takes; robot 2 is not where robot 1 stood when the verdict was made.
TEST(PlannerFeasibility, KeptVerdictLapsesAfterTwoMovesOfItsRobot) {
  Scene s;
  s.kept.forget_all(1);
  s.kept.forget(0, 1);
  const Candidate<2> c = at(Vec<2>(7, 1), {1, -1, -1});
  std::vector<int> viewers;
  EXPECT_EQ(s.kept.feasible_vertex(s.view(), s.sensing, c, 0, 0, viewers), Reject::BodyOverlap);
  s.pos[1] = Vec<2>(0, -20);
  s.kept.note_moves(std::vector<std::uint8_t>{0, 1, 0}, true, std::vector<int>{0, -1, 2});
  s.pos[1] = Vec<2>(0, -30);
  s.pos[2] = Vec<2>(0, -20);
  s.kept.note_moves(std::vector<std::uint8_t>{0, 1, 1}, true, std::vector<int>{0, -1, 1});
  s.kept.bodies.build(s.pos, s.def.R);
  s.index(s.sensing);
  EXPECT_FALSE(s.kept.known_rejected(0, 0));
  EXPECT_EQ(s.kept.feasible_vertex(s.view(), s.sensing, c, 0, 0, viewers), Reject::None);
}

TEST(PlannerFeasibility, KeptEdgeVerdictFollowsItsEndPlaces) {
  Scene s;
  const Candidate<2> c = cut_by_01(s);
  std::vector<int> viewers;
  // Robot 1 leaves (6, 0) for (0, -3) and robot 2 takes (6, 0): the segment is 0-2 now.
  s.pos[1] = Vec<2>(0, -3);
  s.pos[2] = Vec<2>(6, 0);
  s.kept.note_moves(std::vector<std::uint8_t>{0, 1, 1}, true, std::vector<int>{0, -1, 1});
  s.kept.bodies.build(s.pos, s.def.R);
  const CsrGraph g = CsrGraph::from_edges(3, std::vector<std::array<int, 2>>{{0, 1}, {0, 2}});
  s.index(g);
  EXPECT_TRUE(s.kept.known_rejected(0, 0));
  EXPECT_EQ(s.kept.feasible_vertex(s.view(), g, c, 0, 0, viewers), Reject::CutsSensingEdge);
  EXPECT_EQ(s.kept.feasible(s.view(), g, c, viewers), Reject::CutsSensingEdge);
  // Not an edge of the graph given: passed over no more.
  const CsrGraph only_01 = CsrGraph::from_edges(3, std::vector<std::array<int, 2>>{{0, 1}});
  s.index(only_01);
  EXPECT_FALSE(s.kept.known_rejected(0, 0));
  EXPECT_EQ(s.kept.feasible_vertex(s.view(), only_01, c, 0, 0, viewers), Reject::None);
}

// Seeded random pushes (each path robot onto the next one's place, the head onto a new one;
// EdgeFacts::detect_moves finds who took whose place) in a cramped box: every candidate a stream
// gives has the Reject a fresh feasible() gives, and every one it passes over is rejected afresh.
// Verdicts are rewritten to the robots now at their places (counted, so the test is not vacuous).
TEST(PlannerFeasibility, VerdictsFollowingPlacesEqualFreshOnes) {
  PlannerDef def;
  def.degenerate_both_ways = true;
  const RobotDef robot{0.5, 1.0};
  test::FreeBox<2> env{14, 0.5};
  const auto h = make_euclidean<2>(Vec<2>(60, 10));
  Rng rng(31);
  std::vector<Vec<2>> pos = apart_team(rng, 70, 12, 1.05);
  Candidates<2> cands;
  Feasibility<2> kept;
  EdgeFacts<2> facts;
  int followed = 0, passed = 0, streamed_total = 0;
  for (int round = 0; round < 12; ++round) {
    if (round > 0) {
      std::vector<int> path;
      for (int k = 0; k < 10; ++k) path.push_back(static_cast<int>(rng.below(pos.size())));
      std::sort(path.begin(), path.end());
      path.erase(std::unique(path.begin(), path.end()), path.end());
      for (std::size_t k = 0; k + 1 < path.size(); ++k)
        pos[static_cast<std::size_t>(path[k])] = pos[static_cast<std::size_t>(path[k + 1])];
      pos[static_cast<std::size_t>(path.back())] = Vec<2>(rng.uniform(-12, 12), rng.uniform(-12, 12));
    }
    facts.detect_moves(pos);
    kept.note_moves(facts.moved_now, facts.have_prev, facts.origin);
    facts.cx = RipsComplex<2>::build(pos, def.R);
    facts.prev_pos = pos;
    const CsrGraph sensing = CsrGraph::from_edges(static_cast<int>(pos.size()), facts.cx.edges());
    kept.bodies.build(pos, def.R);
    kept.index_sensing(pos, sensing, robot.radius, def.R);
    Feasibility<2> fresh;
    fresh.note_moves(std::vector<std::uint8_t>(pos.size(), 1), false);
    fresh.bodies.build(pos, def.R);
    fresh.index_sensing(pos, sensing, robot.radius, def.R);
    const StepView<2> s{def, robot, env, *h, pos};
    const std::vector<std::vector<Blocked>> before = kept.deg_blocked;
    CandidateStream<2> stream = cands.degenerate_candidates(s, facts, 0, kept, true);
    std::vector<std::vector<std::uint8_t>> seen(pos.size());
    for (std::size_t v = 0; v < pos.size(); ++v) seen[v].assign(cands.deg_cache[v].size(), 0);
    std::vector<int> va, vb;
    for (Candidate<2> c; stream.next(c);) {
      const auto l = static_cast<std::size_t>(stream.last_list());
      const auto i = static_cast<std::size_t>(stream.last_index());
      seen[l][i] = 1;
      ++streamed_total;
      const Reject want = fresh.feasible(s, sensing, c, vb);
      ASSERT_EQ(kept.feasible_vertex(s, sensing, c, stream.last_list(), stream.last_index(), va), want)
          << round << " " << l << " " << i;
      if (want == Reject::None) {
        ASSERT_EQ(va, vb);
      }
    }
    for (std::size_t v = 0; v < pos.size(); ++v) {
      for (std::size_t i = 0; i < seen[v].size(); ++i) {
        const Blocked& m = kept.deg_blocked[v][i];
        if (v < before.size() && i < before[v].size() && before[v][i].reason == m.reason &&
            m.reason != Reject::None && before[v][i].a != m.a)
          ++followed;
        if (seen[v][i]) continue;
        const auto& dc = cands.deg_cache[v][i];
        const Reject got = fresh.feasible(s, sensing, Candidate<2>{dc.key, FrontierKind::Degenerate0, dc.p}, vb);
        if (!(m.reason == Reject::CutsSensingEdge && got == Reject::BodyOverlap)) {
          ASSERT_EQ(got, m.reason) << round << " " << v << " " << i;
        }
        ++passed;
      }
    }
  }
  EXPECT_GT(followed, 20);
  EXPECT_GT(passed, 500);
  EXPECT_GT(streamed_total, 500);
}

// The first tests after index_sensing() scan the robots' edges, later ones use the segment index:
// the same Reject for every candidate of a seeded random team (clustered, so most cut an edge).
TEST(PlannerFeasibility, ScanAndSegmentIndexAgree) {
  PlannerDef def;
  const RobotDef robot{0.5, 1.0};
  test::FreeBox<2> env{60, 0.5};
  const auto h = make_euclidean<2>(Vec<2>(0, 100));
  Rng rng(11);
  std::vector<Vec<2>> pos = apart_team(rng, 40, 15, 1.2);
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
