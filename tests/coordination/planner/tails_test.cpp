#include "coordination/planner/tails.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <limits>

#include "geometry/rng.hpp"

#include "tests/coordination/test_env.hpp"

namespace ripsnav::planner_detail {
namespace {

// A chain 0 (0,0) - 1 (0,6) - 2 (0,12) heading for (0,100), r = 1, R = 10: robot 1 is its only
// cut vertex. The phases before the tail search run on it as in a planning step.
struct Chain {
  PlannerDef def;
  RobotDef robot{1.0, 1.0};
  test::FreeBox<2> env{50, 1.0};
  std::unique_ptr<GoalHeuristic<2>> h = make_euclidean<2>(Vec<2>(0, 100));
  std::vector<Vec<2>> pos{Vec<2>(0, 0), Vec<2>(0, 6), Vec<2>(0, 12)};
  EdgeFacts<2> facts;
  PointGrid<2> bodies;
  TreeSearch<2> search;  // a tree search's scratch
  Tails<2> tails;
  Chain() {
    const StepView<2> s = view();
    facts.detect_moves(pos);
    facts.update_complex(s);
    bodies.build(pos, def.R);
    facts.sense_edges(s, bodies);
    tails.prepare(s, facts, facts.build_graphs(3));
    tails.push_labels(facts);
  }
  StepView<2> view() { return {def, robot, env, *h, pos}; }
};

Candidate<2> ahead(double key) {
  Candidate<2> c{};
  c.kind = FrontierKind::Fence;
  c.p = Vec<2>(0, 18);
  c.key.key = key;
  c.key.simplex = {2, -1, -1};
  return c;
}

TEST(PlannerTails, PrepareKeepsHeuristicAndBestNonCutTail) {
  Chain t;
  EXPECT_EQ(t.facts.is_cut, (std::vector<std::uint8_t>{0, 1, 0}));
  EXPECT_EQ(t.tails.hk, (std::vector<double>{100, 94, 88}));
  EXPECT_EQ(t.tails.comp_best, (std::vector<double>{100}));
  EXPECT_TRUE(t.tails.may_progress(t.def, t.facts, ahead(82), {2}));
  EXPECT_FALSE(t.tails.may_progress(t.def, t.facts, ahead(100), {2}));
}

TEST(PlannerTails, DeepestNonCutLeafIsPushedHeadFirst) {
  Chain t;
  StepPlan<2> plan;
  const Candidate<2> c = ahead(82);
  ASSERT_EQ(t.tails.find_tail(t.view(), t.facts, t.bodies, t.search, c, {2}, false, plan),
            Reject::None);
  EXPECT_EQ(plan.status, PlanStatus::Moved);
  EXPECT_EQ(plan.tail, 0);
  EXPECT_EQ(plan.path, (std::vector<int>{0, 1, 2}));
  EXPECT_EQ(plan.simplex, (std::vector<int>{2}));
  ASSERT_EQ(plan.moves.size(), 3u);
  EXPECT_EQ(plan.moves[0].to, Vec<2>(0, 18));
  EXPECT_EQ(plan.moves[2].to, Vec<2>(0, 6));
  // No robot is farther from the goal than the node.
  StepPlan<2> none;
  EXPECT_EQ(t.tails.find_tail(t.view(), t.facts, t.bodies, t.search, ahead(150), {2}, false, none),
            Reject::NoProgress);
  EXPECT_EQ(none.status, PlanStatus::FixedPoint);
}

TEST(PlannerTails, SpansComponentsReadsMotionLabels) {
  EdgeFacts<2> facts;
  facts.motion_label = {0, 0, 1};
  EXPECT_FALSE(Tails<2>::spans_components(facts, {0, 1}));
  EXPECT_TRUE(Tails<2>::spans_components(facts, {0, 2}));
}

// A head leaving alone needs another viewer or a robot within R - r (not R) of the node.
TEST(PlannerTails, AnchoredNeedsALinkWithinRMinusR) {
  Chain t;
  const StepView<2> s = t.view();
  EXPECT_TRUE(Tails<2>::anchored(s, t.bodies, Vec<2>(0, 18), 2, {2, 1}));
  EXPECT_FALSE(Tails<2>::anchored(s, t.bodies, Vec<2>(0, 18), 2, {2}));
  // Robot 1 at 8.5 / 9.5 of the node; the sight line passes the leaving robot's place.
  EXPECT_TRUE(Tails<2>::anchored(s, t.bodies, Vec<2>(0, 14.5), 2, {2}));
  EXPECT_FALSE(Tails<2>::anchored(s, t.bodies, Vec<2>(0, 15.5), 2, {2}));
}

// The link memo kept across steps: after each begin_later(g0) of a sequence of random graphs
// (a few edges added or removed each time, as a step changes the sensing graph near its movers),
// every robot's link_ok equals link_connected on that graph. Robots are asked in a random subset
// each round, so stale entries would survive to be read later.
TEST(PlannerTails, LinkMemoKeptAcrossStepsEqualsFresh) {
  Rng rng(5);
  const int n = 60;
  std::vector<std::array<int, 2>> edges;
  for (int a = 0; a < n; ++a)
    for (int b = a + 1; b < n; ++b)
      if (rng.below(8) == 0) edges.push_back({a, b});
  Tails<2> tails;
  LaterPushContext ctx;
  std::vector<std::uint8_t> seen;
  std::vector<int> queue;
  int forgotten_and_changed = 0;
  for (int round = 0; round < 200; ++round) {
    for (int k = 0; k < 3; ++k) {  // toggle a few edges
      const int a = static_cast<int>(rng.below(n)), b = static_cast<int>(rng.below(n));
      if (a == b) continue;
      const std::array<int, 2> e{std::min(a, b), std::max(a, b)};
      const auto it = std::find(edges.begin(), edges.end(), e);
      if (it == edges.end()) edges.push_back(e);
      else edges.erase(it);
    }
    ctx.start(n, CsrGraph::from_edges(n, edges));
    const std::vector<std::uint8_t> before = tails.link_memo;
    tails.begin_later(ctx.g0);
    tails.later = &ctx;
    for (int t = 0; t < n; ++t) {
      const bool fresh = link_connected(ctx.g0, t, seen, queue);
      if (!before.empty() && before[static_cast<std::size_t>(t)] != 0 &&
          tails.link_memo[static_cast<std::size_t>(t)] == 0 &&
          (before[static_cast<std::size_t>(t)] == 1) != fresh)
        ++forgotten_and_changed;
      if (rng.below(3) == 0) {
        ASSERT_EQ(tails.link_ok(t), fresh) << round << " " << t;
      }
    }
    tails.later = nullptr;
  }
  EXPECT_GT(forgotten_and_changed, 10);  // the rounds did change links that had been memoized
}

// want_tails() flags the possible tails of the viewers' components only, from the robots grouped
// by component: on seeded random motion and push graphs (several components, viewers in one to
// six of them, the wanted flags reused between calls) it equals the flags of every robot there.
TEST(PlannerTails, WantedTailsAreThoseOfTheViewersComponents) {
  Rng rng(41);
  const int n = 90;
  EdgeFacts<2> facts;
  Tails<2> tails;
  std::vector<std::uint8_t> wanted;
  int multi = 0, many = 0, flagged = 0;
  for (int round = 0; round < 40; ++round) {
    std::vector<std::array<int, 2>> motion, push;
    for (int a = 0; a < n; ++a)
      for (int b = a + 1; b < n; ++b)
        if (rng.below(60) == 0) {
          motion.push_back({a, b});
          if (rng.below(3) != 0) push.push_back({a, b});
        }
    facts.motion = CsrGraph::from_edges(n, motion);
    facts.push = CsrGraph::from_edges(n, push);
    tails.group_motion(facts, connected_components(facts.motion, facts.motion_label));
    tails.push_label_ok = false;
    tails.push_labels(facts);
    tails.tail_hk.assign(static_cast<std::size_t>(n), -std::numeric_limits<double>::infinity());
    for (double& v : tails.tail_hk)
      if (rng.below(4) != 0) v = rng.uniform(0, 100);
    for (int trial = 0; trial < 30; ++trial) {
      std::vector<int> viewers;
      const int nv = 1 + static_cast<int>(rng.below(6));
      for (int k = 0; k < nv; ++k) viewers.push_back(static_cast<int>(rng.below(n)));
      Candidate<2> c{};
      c.key.key = rng.uniform(0, 100);
      for (const CsrGraph* g : {&facts.motion, &facts.push}) {
        const std::vector<int>& label = g == &facts.push ? tails.push_label : facts.motion_label;
        std::vector<int> comps;
        for (const int v : viewers) comps.push_back(label[static_cast<std::size_t>(v)]);
        std::sort(comps.begin(), comps.end());
        comps.erase(std::unique(comps.begin(), comps.end()), comps.end());
        multi += comps.size() > 1;
        many += comps.size() > 4;
        const int num = tails.want_tails(*g, facts, c, viewers, 0.5, wanted);
        int expect = 0;
        for (int k = 0; k < n; ++k) {
          const auto kk = static_cast<std::size_t>(k);
          if (!std::binary_search(comps.begin(), comps.end(), label[kk])) continue;
          const bool tail = tails.tail_hk[kk] > c.key.key + 0.5;
          ASSERT_EQ(wanted[kk] != 0, tail) << round << " " << trial << " " << k;
          expect += tail;
        }
        ASSERT_EQ(num, expect);
        flagged += expect;
      }
    }
  }
  EXPECT_GT(multi, 100);
  EXPECT_GT(many, 5);
  EXPECT_GT(flagged, 1000);
}

}  // namespace
}  // namespace ripsnav::planner_detail
