#include "coordination/decentralized/event_queue.hpp"

#include <gtest/gtest.h>

#include <queue>
#include <vector>

#include "geometry/rng.hpp"

namespace ripsnav {
namespace {

struct Ev {
  double time;
  std::uint64_t seq;
};
struct Later {
  bool operator()(const Ev& a, const Ev& b) const {
    return a.time > b.time || (a.time == b.time && a.seq > b.seq);
  }
};

TEST(MonotoneQueue, EqualTimesLeaveInPushOrder) {
  MonotoneQueue<Ev> q;
  q.push({2.0, 0});
  q.push({1.0, 1});
  q.push({2.0, 2});
  q.push({1.0, 3});
  std::vector<std::uint64_t> out;
  while (!q.empty()) {
    out.push_back(q.top().seq);
    q.pop();
  }
  EXPECT_EQ(out, (std::vector<std::uint64_t>{1, 3, 0, 2}));
}

TEST(MonotoneQueue, ZeroAndNegativeZeroAreOneTime) {
  MonotoneQueue<Ev> q;
  q.push({0.0, 0});
  q.push({-0.0, 1});
  q.push({0.0, 2});
  EXPECT_EQ(q.size(), 3u);
  for (std::uint64_t s = 0; s < 3; ++s) {
    EXPECT_EQ(q.top().seq, s);
    q.pop();
  }
  EXPECT_TRUE(q.empty());
}

// The simulator's use: pop the earliest, push later ones (never before the last taken), with
// many exact ties (constant latency) and a wide spread of magnitudes; the order must equal a
// binary heap's on (time, seq).
TEST(MonotoneQueue, SeededRandomTrafficMatchesABinaryHeap) {
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    Rng rng(seed);
    MonotoneQueue<Ev> q;
    std::priority_queue<Ev, std::vector<Ev>, Later> ref;
    std::uint64_t seq = 0;
    double now = 0;
    const auto push = [&](double t) {
      q.push({t, seq});
      ref.push({t, seq});
      ++seq;
    };
    for (int k = 0; k < 20; ++k) push(rng.uniform(0, 5));
    for (int step = 0; step < 20000 && !ref.empty(); ++step) {
      ASSERT_EQ(q.size(), ref.size());
      ASSERT_EQ(q.top().seq, ref.top().seq) << "seed " << seed << " step " << step;
      ASSERT_EQ(q.top().time, ref.top().time);
      now = ref.top().time;
      q.pop();
      ref.pop();
      const int fan = static_cast<int>(rng.below(4));
      for (int f = 0; f < fan && seq < 15000; ++f) {
        const double u = rng.uniform();
        const double dt = u < 0.3 ? 0.0 : u < 0.6 ? 1.0 : u < 0.9 ? rng.uniform(0, 2) : rng.uniform(0, 1e6);
        push(now + dt);
      }
    }
    EXPECT_EQ(q.size(), ref.size());
  }
}

// A timer may fire between the last event taken and the earliest one still queued, and its
// handler push events before that earliest one: they must still leave first, in order.
TEST(MonotoneQueue, PushesBeforeThePeekedEarliestLeaveFirst) {
  MonotoneQueue<Ev> q;
  q.push({1.0, 0});
  q.push({8.0, 1});
  q.push({9.0, 2});
  EXPECT_EQ(q.top().seq, 0u);
  q.pop();                      // now = 1
  EXPECT_EQ(q.top().seq, 1u);   // peeks 8 (the reference moves to 8)
  q.push({3.0, 3});             // a timer at 2 sends with latency 1
  q.push({3.0, 4});
  q.push({2.5, 5});
  q.push({8.0, 6});
  std::vector<std::uint64_t> out;
  while (!q.empty()) {
    out.push_back(q.top().seq);
    q.pop();
  }
  EXPECT_EQ(out, (std::vector<std::uint64_t>{5, 3, 4, 1, 6, 2}));
}

}  // namespace
}  // namespace ripsnav
