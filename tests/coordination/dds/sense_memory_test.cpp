// SenseMemory: a robot's remembered answers of its own obstacle sensing (DDS agent side).
#include "coordination/dds/sense_memory.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "geometry/rng.hpp"

namespace ripsnav {
namespace {

using Q = SenseQuery<2>;

TEST(SenseMemory, RecallsOnlyBatchesWhoseAskedQueriesItWasAnswered) {
  SenseMemory<2> m;
  const std::vector<Q> batch{{SenseKind::BodyFits, Vec2(1, 2), Vec2(9, 9), false},
                             {SenseKind::SightClear, Vec2(1, 2), Vec2(3, 4), true},
                             {SenseKind::SweptClear, Vec2(1, 2), Vec2(3, 4), false}};
  std::vector<std::uint8_t> out;
  EXPECT_FALSE(m.recall(batch, out));
  m.remember(batch, {1, 0, 1});
  EXPECT_EQ(m.size(), 3u);
  ASSERT_TRUE(m.recall(batch, out));
  EXPECT_EQ(out, (std::vector<std::uint8_t>{1, 0, 1}));
  // Another batch of known queries, in another order: answered from memory.
  const std::vector<Q> other{batch[2], batch[0]};
  ASSERT_TRUE(m.recall(other, out));
  EXPECT_EQ(out, (std::vector<std::uint8_t>{1, 1}));
  // The same points as another kind, or one coordinate a ulp away: unknown.
  EXPECT_FALSE(m.recall(std::vector<Q>{{SenseKind::SweptClear, Vec2(1, 2), Vec2(1, 2), false}}, out));
  EXPECT_FALSE(m.recall(std::vector<Q>{{SenseKind::SightClear, Vec2(3, 4), Vec2(1, 2), false}}, out));
  EXPECT_FALSE(m.recall(std::vector<Q>{{SenseKind::BodyFits, Vec2(1, std::nextafter(2.0, 3.0)), Vec2(0, 0), false}}, out));
  // A body query's unused second point is no part of it.
  ASSERT_TRUE(m.recall(std::vector<Q>{{SenseKind::BodyFits, Vec2(1, 2), Vec2(-5, 0), false}}, out));
  EXPECT_EQ(out, (std::vector<std::uint8_t>{1}));
}

TEST(SenseMemory, SkippedQueriesAreNeitherRememberedNorNeeded) {
  SenseMemory<2> m;
  // The body does not fit, so the if_prev sight query was not asked: it is not remembered.
  const std::vector<Q> batch{{SenseKind::BodyFits, Vec2(0, 0), Vec2(0, 0), false},
                             {SenseKind::SightClear, Vec2(0, 0), Vec2(5, 0), true}};
  m.remember(batch, {0, 0});
  EXPECT_EQ(m.size(), 1u);
  std::vector<std::uint8_t> out;
  ASSERT_TRUE(m.recall(batch, out));  // recalled: the body still does not fit, the sight is skipped
  EXPECT_EQ(out, (std::vector<std::uint8_t>{0, 0}));
  // Asked on its own, the sight query is unknown.
  EXPECT_FALSE(m.recall(std::vector<Q>{{SenseKind::SightClear, Vec2(0, 0), Vec2(5, 0), false}}, out));
}

// Seeded property: against a fixed answer function (a static world), a memory fed with the
// answers of random batches recalls exactly what the function answers, skips included.
TEST(SenseMemory, RecalledBatchesEqualTheWorldsAnswers) {
  const auto world = [](const Q& q) {
    const double v = q.a.x() * 3 + q.a.y() + (q.kind == SenseKind::BodyFits ? 0 : q.b.x() - 2 * q.b.y());
    return static_cast<std::uint8_t>(static_cast<long long>(std::floor(v)) % 3 != 0);
  };
  const auto ask = [&](const std::vector<Q>& qs) {
    std::vector<std::uint8_t> out(qs.size(), 0);
    for (std::size_t i = 0; i < qs.size(); ++i)
      if (!(qs[i].if_prev && (i == 0 || out[i - 1] == 0))) out[i] = world(qs[i]);
    return out;
  };
  Rng rng(7);
  SenseMemory<2> m;
  int recalled = 0;
  for (int round = 0; round < 2000; ++round) {
    std::vector<Q> qs(1 + rng.next() % 5);
    for (Q& q : qs) {
      q.kind = static_cast<SenseKind>(rng.next() % 3);
      q.a = Vec2(static_cast<double>(rng.next() % 4), static_cast<double>(rng.next() % 3));
      q.b = Vec2(static_cast<double>(rng.next() % 3), static_cast<double>(rng.next() % 2));
      q.if_prev = rng.next() % 2 == 0;
    }
    std::vector<std::uint8_t> out;
    if (m.recall(qs, out)) {
      ++recalled;
      EXPECT_EQ(out, ask(qs)) << round;
    } else {
      m.remember(qs, ask(qs));
    }
  }
  EXPECT_GT(recalled, 1000);
}

}  // namespace
}  // namespace ripsnav
