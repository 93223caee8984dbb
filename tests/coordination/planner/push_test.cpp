#include "coordination/planner/push.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "topology/graph.hpp"

#include "tests/coordination/test_env.hpp"

namespace ripsnav::planner_detail {
namespace {

struct Scene {
  PlannerDef def;
  RobotDef robot{1.0, 1.0};
  test::FreeBox<2> env{50, 1.0};
  std::unique_ptr<GoalHeuristic<2>> h = make_euclidean<2>(Vec<2>(0, 100));
  std::vector<Vec<2>> pos;
  PointGrid<2> bodies;
  PushCheck<2> push;
  explicit Scene(std::vector<Vec<2>> p) : pos(std::move(p)) {
    bodies.build(pos, def.R);
    push.reset(pos.size());
  }
  bool clear(const std::vector<int>& path, const Vec<2>& f, std::vector<Move<2>>& moves) {
    const bool ok = push.push_clear({def, robot, env, *h, pos}, bodies, path, f, moves);
    EXPECT_TRUE(std::all_of(push.moved.begin(), push.moved.end(), [](auto m) { return m == 0; }));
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
      std::vector<Move<2>> moves, built;
      const bool want = s.clear(path, f, moves);
      const bool got = s.push.tree_path_clear({s.def, s.robot, s.env, *s.h, s.pos}, s.bodies, tree.parent, leaf, f);
      ASSERT_EQ(got, want) << "trial " << trial << " leaf " << leaf;
      if (!got) {
        ++blocked;
        continue;
      }
      ++clear;
      PushCheck<2>::path_moves({s.def, s.robot, s.env, *s.h, s.pos}, path, f, built);
      ASSERT_EQ(built.size(), moves.size());
      for (std::size_t k = 0; k < moves.size(); ++k) {
        EXPECT_EQ(built[k].robot, moves[k].robot);
        EXPECT_EQ(built[k].from, moves[k].from);
        EXPECT_EQ(built[k].to, moves[k].to);
      }
    }
  }
  // Both outcomes occur often, so the comparison is not vacuous.
  EXPECT_GT(clear, 100);
  EXPECT_GT(blocked, 100);
}

}  // namespace
}  // namespace ripsnav::planner_detail
