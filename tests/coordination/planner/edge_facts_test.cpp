#include "coordination/planner/edge_facts.hpp"

#include <gtest/gtest.h>

#include <algorithm>

#include "geometry/rng.hpp"

#include "tests/coordination/test_env.hpp"

namespace ripsnav::planner_detail {
namespace {

// r = 1 (so an edge is retested within 3 of a moved robot), R = 10.
struct Scene {
  PlannerDef def;
  RobotDef robot{1.0, 1.0};
  test::FreeBox<2> env{60, 1.0};
  std::unique_ptr<GoalHeuristic<2>> h = make_euclidean<2>(Vec<2>(0, 100));
  PointGrid<2> bodies;
  // One step of phase 1 on pos.
  void sense(EdgeFacts<2>& f, const std::vector<Vec<2>>& pos) {
    const StepView<2> s{def, robot, env, *h, pos};
    f.detect_moves(pos);
    f.update_complex(s);
    bodies.build(pos, def.R);
    f.sense_edges(s, bodies);
    f.build_graphs(static_cast<int>(pos.size()));
  }
};

int reuse_of(const EdgeFacts<2>& f, std::array<int, 2> e) {
  const auto& edges = f.cx.edges();
  const auto it = std::find(edges.begin(), edges.end(), e);
  EXPECT_NE(it, edges.end());
  return it == edges.end() ? -1 : f.reuse[static_cast<std::size_t>(it - edges.begin())];
}

// Robots 0-3 on a line 6 apart, 4-5 far away; robot 3 moves from (18,0) to (14,1), joining 1.
TEST(PlannerEdgeFacts, ReusesFactsOfEdgesNothingMovedNear) {
  Scene sc;
  std::vector<Vec<2>> pos{Vec<2>(0, 0),  Vec<2>(6, 0),  Vec<2>(12, 0),
                          Vec<2>(18, 0), Vec<2>(40, 0), Vec<2>(46, 0)};
  EdgeFacts<2> f;
  sc.sense(f, pos);
  EXPECT_FALSE(f.have_prev);
  EXPECT_EQ(f.num_moved, pos.size());
  EXPECT_TRUE(std::all_of(f.reuse.begin(), f.reuse.end(), [](auto r) { return r == 0; }));
  pos[3] = Vec<2>(14, 1);
  sc.sense(f, pos);
  EXPECT_TRUE(f.have_prev);
  EXPECT_EQ(f.num_moved, 1u);
  EXPECT_EQ(f.moved_now, (std::vector<std::uint8_t>{0, 0, 0, 1, 0, 0}));
  EXPECT_EQ(reuse_of(f, {0, 1}), 2);  // next to a mover, but 8 or more from (18,0) and (14,1)
  EXPECT_EQ(reuse_of(f, {1, 2}), 1);  // (14,1) is 2.2 from it: swept clearance only
  EXPECT_EQ(reuse_of(f, {1, 3}), 0);  // a moved end
  EXPECT_EQ(reuse_of(f, {2, 3}), 0);
  EXPECT_EQ(reuse_of(f, {4, 5}), 2);  // far from both places
  // The same graphs as a first step on these positions.
  EdgeFacts<2> fresh;
  sc.sense(fresh, pos);
  EXPECT_EQ(f.sens_edges, fresh.sens_edges);
  EXPECT_EQ(f.motion_edges, fresh.motion_edges);
  EXPECT_EQ(f.push_edges, fresh.push_edges);
}

// Sight, swept clearance and push clearance per edge: a body on segment 0-2 blocks its sight; a
// body 1.5 from segment 3-4 leaves it motion-clear but not push-clear; the box wall (x = 60)
// makes a swept edge to a robot near it fail.
TEST(PlannerEdgeFacts, EdgeListsFollowTheFacts) {
  Scene sc;
  const std::vector<Vec<2>> pos{Vec<2>(0, 0), Vec<2>(4, 0), Vec<2>(8, 0),
                                Vec<2>(30, 0), Vec<2>(38, 0), Vec<2>(34, 1.5),
                                Vec<2>(52, 0), Vec<2>(59.5, 0)};
  EdgeFacts<2> f;
  sc.sense(f, pos);
  const auto has = [](const std::vector<std::array<int, 2>>& l, std::array<int, 2> e) {
    return std::find(l.begin(), l.end(), e) != l.end();
  };
  EXPECT_TRUE(has(f.cx.edges(), {0, 2}));
  EXPECT_FALSE(has(f.sens_edges, {0, 2}));
  EXPECT_TRUE(has(f.push_edges, {0, 1}));
  EXPECT_TRUE(has(f.motion_edges, {3, 4}));
  EXPECT_FALSE(has(f.push_edges, {3, 4}));
  EXPECT_TRUE(has(f.sens_edges, {6, 7}));
  EXPECT_FALSE(has(f.motion_edges, {6, 7}));
  // Robot 7's only motion link fails: its own motion component.
  EXPECT_NE(f.motion_label[6], f.motion_label[7]);
  EXPECT_EQ(f.motion_label[3], f.motion_label[4]);
}

// Communication components count the complex's edges (sight or not), sensing components the
// sensing edges: robots 0-1-2 6 apart and 3-4 far away, with the sensing edges given by hand.
TEST(PlannerEdgeFacts, CommunicationComponentsCountEveryEdgeOfTheComplex) {
  const std::vector<Vec<2>> pos{Vec<2>(0, 0), Vec<2>(6, 0), Vec<2>(12, 0), Vec<2>(40, 0), Vec<2>(46, 0)};
  EdgeFacts<2> f;
  f.cx = RipsComplex<2>::build(pos, 10);
  const auto graphs = [&](std::vector<std::array<int, 2>> sensing) {
    f.sens_edges = sensing;
    f.motion_edges = sensing;
    f.push_edges.clear();
    f.build_graphs(static_cast<int>(pos.size()));
  };
  graphs({{0, 1}, {1, 2}, {3, 4}});
  EXPECT_EQ(f.sensing_components, 2);
  EXPECT_EQ(f.comm_components, 2);
  graphs({{0, 1}, {3, 4}});  // no sight 1-2: two sensing components there, still one group
  EXPECT_EQ(f.sensing_components, 3);
  EXPECT_EQ(f.comm_components, 2);
  // Robots 0-2 alone: one group whether or not 1-2 has sight.
  f.cx = RipsComplex<2>::build(std::vector<Vec<2>>(pos.begin(), pos.begin() + 3), 10);
  for (const auto& sensing : {std::vector<std::array<int, 2>>{{0, 1}}, std::vector<std::array<int, 2>>{{0, 1}, {1, 2}}}) {
    f.sens_edges = sensing;
    f.motion_edges = sensing;
    f.build_graphs(3);
    EXPECT_EQ(f.sensing_components, 3 - static_cast<int>(sensing.size()));
    EXPECT_EQ(f.comm_components, 1);
  }
}

// Seeded pushes (a path moves into its parents' places, the head to a new place): every edge's
// reuse class equals its definition, pair by pair. 0: an end place is new or the two places had
// no edge; 1: a vacated or new place lies within 3r of the segment (the same double formula as
// the planner's); 2: otherwise.
TEST(PlannerEdgeFacts, ReuseClassesMatchTheirDefinition) {
  Scene sc;
  Rng rng(5);
  std::vector<Vec<2>> pos;
  for (int i = 0; i < 220; ++i) pos.push_back(Vec<2>(rng.uniform(2, 58), rng.uniform(2, 58)));
  EdgeFacts<2> f;
  sc.sense(f, pos);
  std::size_t ones = 0, twos = 0;
  for (int round = 0; round < 12; ++round) {
    const std::vector<Vec<2>> old = pos;
    const RipsComplex<2> old_cx = f.cx;
    std::vector<int> path;  // tail first
    while (path.size() < 6) {
      const int k = static_cast<int>(rng.below(pos.size()));
      if (std::find(path.begin(), path.end(), k) == path.end()) path.push_back(k);
    }
    for (std::size_t k = 0; k + 1 < path.size(); ++k) pos[static_cast<std::size_t>(path[k])] = old[static_cast<std::size_t>(path[k + 1])];
    pos[static_cast<std::size_t>(path.back())] = Vec<2>(rng.uniform(2, 58), rng.uniform(2, 58));
    sc.sense(f, pos);
    const auto index_of = [](const std::vector<Vec<2>>& at, const Vec<2>& p) {
      for (std::size_t i = 0; i < at.size(); ++i)
        if (at[i] == p) return static_cast<int>(i);
      return -1;
    };
    std::vector<Vec<2>> changed;
    for (const Vec<2>& p : pos)
      if (index_of(old, p) < 0) changed.push_back(p);
    for (const Vec<2>& p : old)
      if (index_of(pos, p) < 0) changed.push_back(p);
    ASSERT_EQ(changed.size(), 2u);
    const auto& edges = f.cx.edges();
    for (std::size_t e = 0; e < edges.size(); ++e) {
      const Vec<2>& a = pos[static_cast<std::size_t>(edges[e][0])];
      const Vec<2>& b = pos[static_cast<std::size_t>(edges[e][1])];
      const int oa = index_of(old, a), ob = index_of(old, b);
      const auto& was = old_cx.edges();
      const std::array<int, 2> w{std::min(oa, ob), std::max(oa, ob)};
      int want = oa >= 0 && ob >= 0 && std::find(was.begin(), was.end(), w) != was.end() ? 2 : 0;
      for (const Vec<2>& c : changed) {
        const Vec<2> d = b - a;
        const double t = std::clamp((c - a).dot(d) / d.squaredNorm(), 0.0, 1.0);
        if (want == 2 && (c - (a + t * d)).squaredNorm() <= 9.0) want = 1;
      }
      ASSERT_EQ(static_cast<int>(f.reuse[e]), want) << "round " << round << " edge " << e;
      ones += want == 1;
      twos += want == 2;
    }
  }
  EXPECT_GT(ones, 50u);
  EXPECT_GT(twos, 1000u);
}

}  // namespace
}  // namespace ripsnav::planner_detail
