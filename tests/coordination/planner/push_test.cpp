#include "coordination/planner/push.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "geometry/predicates.hpp"
#include "topology/graph.hpp"

#include "tests/coordination/test_env.hpp"

namespace ripsnav::planner_detail {
namespace {

// The sequential push written out move by move (the reference the memoized tree check must
// equal): the head moves to f first, then each robot into the place of the one ahead of it;
// each move must clear obstacles, the bodies still in place and the ones that already arrived.
template <int D>
bool sequential_push_clear(const StepView<D>& s, const PointGrid<D>& bodies,
                           const std::vector<int>& path, const Vec<D>& f) {
  const double r2 = 2 * s.robot.radius;
  std::vector<std::uint8_t> moved(s.pos.size(), 0);
  std::vector<Vec<D>> arrived;
  for (std::size_t k = path.size(); k-- > 0;) {
    const int v = path[k];
    const Vec<D>& from = s.pos[v];
    const Vec<D> to = k + 1 == path.size() ? f : s.pos[path[k + 1]];
    if (!s.env.swept_clear(from, to)) return false;
    if (bodies.segment_near_body(from, to, r2, true, v, -1, moved)) return false;
    for (const Vec<D>& q : arrived)
      if (compare_point_segment_distance<D>(q, from, to, r2) == Sign::Negative) return false;
    arrived.push_back(to);
    moved[static_cast<std::size_t>(v)] = 1;
  }
  return true;
}

struct Scene {
  PlannerDef def;
  RobotDef robot{1.0, 1.0};
  test::FreeBox<2> env{50, 1.0};
  std::unique_ptr<GoalHeuristic<2>> h = make_euclidean<2>(Vec<2>(0, 100));
  std::vector<Vec<2>> pos;
  PointGrid<2> bodies;
  PushCheck<2> push;
  explicit Scene(std::vector<Vec<2>> p) : pos(std::move(p)) { bodies.build(pos, def.R); }
  StepView<2> view() { return {def, robot, env, *h, pos}; }
  // A path as a tree (each robot's parent is the one ahead of it), checked the planner's way.
  bool clear(const std::vector<int>& path, const Vec<2>& f, std::vector<Move<2>>& moves) {
    std::vector<int> parent(pos.size(), -1);
    for (std::size_t k = 0; k + 1 < path.size(); ++k) parent[path[k]] = path[k + 1];
    push.begin_tree(pos.size());
    const bool ok = push.tree_path_clear(view(), bodies, parent, path.front(), f);
    EXPECT_EQ(ok, sequential_push_clear<2>(view(), bodies, path, f));
    moves.clear();
    if (ok) PushCheck<2>::path_moves(view(), path, f, moves);
    return ok;
  }
};

// path[0] is the tail, path.back() the head: the head moves to f first, then each robot into the
// place of the one ahead of it.
TEST(PlannerPushCheck, ChainMovesHeadFirst) {
  Scene s({Vec<2>(0, 0), Vec<2>(6, 0), Vec<2>(12, 0)});
  std::vector<Move<2>> moves;
  ASSERT_TRUE(s.clear({0, 1, 2}, Vec<2>(18, 0), moves));
  ASSERT_EQ(moves.size(), 3u);
  EXPECT_EQ(moves[0].robot, 2);
  EXPECT_EQ(moves[0].to, Vec<2>(18, 0));
  EXPECT_EQ(moves[1].robot, 1);
  EXPECT_EQ(moves[1].from, Vec<2>(6, 0));
  EXPECT_EQ(moves[1].to, Vec<2>(12, 0));
  EXPECT_EQ(moves[2].robot, 0);
  EXPECT_EQ(moves[2].to, Vec<2>(6, 0));
}

TEST(PlannerPushCheck, BodyInPlaceOrObstacleBlocks) {
  std::vector<Move<2>> moves;
  // Robot 3 within 2r of the head's sweep.
  Scene s({Vec<2>(0, 0), Vec<2>(6, 0), Vec<2>(12, 0), Vec<2>(15, 1.5)});
  EXPECT_FALSE(s.clear({0, 1, 2}, Vec<2>(18, 0), moves));
  EXPECT_TRUE(moves.empty());
  // Out of the box.
  Scene t({Vec<2>(30, 0), Vec<2>(36, 0), Vec<2>(42, 0)});
  EXPECT_FALSE(t.clear({0, 1, 2}, Vec<2>(49.5, 0), moves));
  EXPECT_TRUE(moves.empty());
}

// The head's start is free once it moved, but where it arrived counts: robot 0's sweep up the
// y axis passes 1.5 from the head's new place.
TEST(PlannerPushCheck, ArrivedBodiesCount) {
  Scene s({Vec<2>(0, 0), Vec<2>(0, 6)});
  std::vector<Move<2>> moves;
  EXPECT_FALSE(s.clear({0, 1}, Vec<2>(1.5, 3), moves));
  EXPECT_TRUE(s.clear({0, 1}, Vec<2>(2.5, 3), moves));
  EXPECT_EQ(moves.size(), 2u);
}

// The memoized tree check decides every path of a tree exactly as the sequential push does, on
// crowded random scenes where many pushes are blocked by bodies, by each other and by the box.
TEST(PlannerPushCheck, TreePathsDecideLikeTheSequentialPush) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> coord(-20.0, 20.0);
  int clear = 0, blocked = 0;
  for (int trial = 0; trial < 60; ++trial) {
    std::vector<Vec<2>> pos;
    while (pos.size() < 40) {
      const Vec<2> p(std::round(coord(rng) * 4) / 4, std::round(coord(rng) * 4) / 4);
      bool apart = true;
      for (const Vec<2>& q : pos) apart = apart && (p - q).norm() >= 2.0;
      if (apart) pos.push_back(p);
    }
    Scene s(pos);
    std::vector<std::array<int, 2>> edges;
    for (int i = 0; i < 40; ++i)
      for (int j = i + 1; j < 40; ++j)
        if ((pos[i] - pos[j]).norm() <= 9.0) edges.push_back({i, j});
    CsrGraph g;
    g.assign(40, edges);
    std::vector<double> key(40);
    for (int i = 0; i < 40; ++i) key[i] = pos[i].y();
    const std::vector<int> roots{trial % 40, (trial * 7 + 3) % 40};
    HopTree tree;
    bfs_hop_tree(g, roots, key, tree);
    const Vec<2> f(std::round(coord(rng) * 4) / 4, 19.0);
    s.push.begin_tree(pos.size());
    for (int leaf = 0; leaf < 40; ++leaf) {
      if (tree.depth[leaf] <= 0) continue;
      std::vector<int> path;
      for (int u = leaf; u >= 0; u = tree.parent[u]) path.push_back(u);
      const bool want = sequential_push_clear<2>(s.view(), s.bodies, path, f);
      const bool got = s.push.tree_path_clear(s.view(), s.bodies, tree.parent, leaf, f);
      ASSERT_EQ(got, want) << "trial " << trial << " leaf " << leaf;
      ++(got ? clear : blocked);
    }
  }
  // Both outcomes occur often, so the comparison is not vacuous.
  EXPECT_GT(clear, 100);
  EXPECT_GT(blocked, 100);
}

}  // namespace
}  // namespace ripsnav::planner_detail
