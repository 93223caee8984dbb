#include "coordination/planner/push.hpp"

#include <gtest/gtest.h>

#include <algorithm>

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

}  // namespace
}  // namespace ripsnav::planner_detail
