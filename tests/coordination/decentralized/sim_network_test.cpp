// SimNetwork: range decided exactly at send time, exact constant latencies, uniform reordering
// within its bounds, loss, duplication, silent robots, broadcast neighbourhoods against brute
// force (linear scan and grid), counters that add up, latency text parsing, and a bit-identical
// delivery trace for one seed. Plus the wire format of Message.
#include "coordination/decentralized/sim_network.hpp"

#include <gtest/gtest.h>

#include <bit>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <tuple>
#include <vector>

#include "geometry/predicates.hpp"
#include "geometry/rng.hpp"
#include "maps/input_error.hpp"

namespace ripsnav {
namespace {

double up(double x) { return std::nextafter(x, std::numeric_limits<double>::infinity()); }

struct Delivery {
  double time = 0;
  int to = -1;
  Message msg;
  bool operator==(const Delivery& o) const {
    return std::bit_cast<std::uint64_t>(time) == std::bit_cast<std::uint64_t>(o.time) &&
           to == o.to && msg == o.msg;
  }
};

// Registers a recording handler on every robot.
std::vector<Delivery>& record(SimNetwork& net, std::vector<Delivery>& out) {
  for (int r = 0; r < net.robots(); ++r)
    net.on_receive(r, [&net, &out, r](const Message& m) { out.push_back({net.now(), r, m}); });
  return out;
}

Message tagged(std::int32_t tag, std::uint8_t stage = 0, std::uint64_t epoch = 0) {
  Message m;
  m.ids[0] = tag;
  m.stage = stage;
  m.epoch = epoch;
  return m;
}

SimNetworkDef def_with(const char* latency, double loss = 0, double dup = 0, double R = 10,
                       std::uint64_t seed = 1) {
  SimNetworkDef d;
  d.latency = parse_latency(latency);
  d.loss = loss;
  d.dup = dup;
  d.R = R;
  d.seed = seed;
  return d;
}

// On an idle network: what every aggregate must satisfy.
void expect_balanced(const TrafficCounts& c) {
  EXPECT_EQ(c.links + c.duplicated, c.lost + c.delivered + c.dropped);
  EXPECT_EQ(c.bytes_sent, c.sent * Message::kWireBytes);
  EXPECT_EQ(c.bytes_delivered, c.delivered * Message::kWireBytes);
}

std::vector<Vec2> random_team(int n, double half, std::uint64_t seed) {
  Rng rng(seed);
  std::vector<Vec2> p(static_cast<std::size_t>(n));
  for (auto& q : p) q = Vec2(rng.uniform(-half, half), rng.uniform(-half, half));
  return p;
}

TEST(SimNetwork, WireFormatRoundTrip) {
  Message m;
  m.sender = 7;
  m.receiver = kBroadcast;
  m.epoch = 0x0102030405060708ull;
  m.stage = 3;
  for (std::size_t i = 0; i < Message::kSlots; ++i) {
    m.values[i] = -1.5 * static_cast<double>(i) + 0.1;
    m.ids[i] = static_cast<std::int32_t>(i) - 4;
  }
  m.values[7] = std::numeric_limits<double>::denorm_min();
  const WireBytes w = encode(m);
  EXPECT_EQ(w.size(), 113u);
  EXPECT_EQ(std::to_integer<int>(w[0]), 7);
  EXPECT_EQ(std::to_integer<int>(w[4]), 0xff);  // -1 little-endian
  EXPECT_EQ(std::to_integer<int>(w[8]), 0x08);  // epoch, least significant byte first
  EXPECT_EQ(std::to_integer<int>(w[15]), 0x01);
  EXPECT_EQ(std::to_integer<int>(w[16]), 3);
  EXPECT_EQ(decode(w), m);
}

TEST(SimNetwork, OutOfRangeNotDeliveredExactlyRIsInRange) {
  SimNetwork net(4, def_with("const:1"));
  const std::vector<Vec2> pos = {{0, 0}, {10, 0}, {up(10.0), 0}, {6, 8}};  // |0-3| = 10 exactly
  net.set_positions(pos);
  std::vector<Delivery> got;
  record(net, got);
  net.send(0, 1, tagged(1));
  net.send(0, 2, tagged(2));
  net.send(0, 3, tagged(3));
  net.send(1, 2, tagged(4));
  EXPECT_EQ(net.run_until_idle(), RunStatus::Idle);
  ASSERT_EQ(got.size(), 3u);
  EXPECT_EQ(got[0].to, 1);
  EXPECT_EQ(got[1].to, 3);
  EXPECT_EQ(got[2].to, 2);  // from 1
  EXPECT_EQ(got[0].msg.sender, 0);
  EXPECT_EQ(got[0].msg.receiver, 1);
  const TrafficCounts t = net.counters().total;
  EXPECT_EQ(t.sent, 4u);
  EXPECT_EQ(t.unreachable, 1u);
  EXPECT_EQ(t.links, 3u);
  EXPECT_EQ(net.counters().at(0, 0).unreachable, 1u);

  // 3D: |(3, 4, 12)| = 13 exactly.
  SimNetwork net3(3, def_with("const:1", 0, 0, 13));
  const std::vector<Vec3> p3 = {{0, 0, 0}, {3, 4, 12}, {3, 4, up(12.0)}};
  net3.set_positions(p3);
  std::vector<Delivery> got3;
  record(net3, got3);
  net3.broadcast(0, tagged(5));
  net3.run_until_idle();
  ASSERT_EQ(got3.size(), 1u);
  EXPECT_EQ(got3[0].to, 1);
}

TEST(SimNetwork, RangeIsDecidedAtSendTime) {
  SimNetwork net(2, def_with("const:1"));
  std::vector<Vec2> pos = {{0, 0}, {5, 0}};
  net.set_positions(pos);
  std::vector<Delivery> got;
  record(net, got);
  net.send(0, 1, tagged(1));
  pos[1] = Vec2(50, 0);  // the receiver leaves while the message is in flight
  net.set_positions(pos);
  net.send(0, 1, tagged(2));
  net.run_until_idle();
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].msg.ids[0], 1);
}

TEST(SimNetwork, ConstLatencyGivesExactTimesAndTiesKeepSendOrder) {
  SimNetwork net(3, def_with("const:0.5"));
  const std::vector<Vec2> pos = {{0, 0}, {1, 0}, {2, 0}};
  net.set_positions(pos);
  std::vector<Delivery> got;
  record(net, got);
  for (int k = 0; k < 5; ++k) net.send(0, 1 + k % 2, tagged(k));
  net.run_until_idle();
  ASSERT_EQ(got.size(), 5u);
  for (int k = 0; k < 5; ++k) {
    EXPECT_EQ(got[static_cast<std::size_t>(k)].time, 0.5);
    EXPECT_EQ(got[static_cast<std::size_t>(k)].msg.ids[0], k);
  }
  EXPECT_EQ(net.now(), 0.5);
  net.step_until(2.0);
  EXPECT_EQ(net.now(), 2.0);
  net.send(2, 1, tagged(9));
  net.run_until_idle();
  ASSERT_EQ(got.size(), 6u);
  EXPECT_EQ(got[5].time, 2.5);
  EXPECT_EQ(net.counters().last_idle_ms, 2.5);

  SimNetwork zero(2, def_with("const:0"));
  zero.set_positions(std::span<const Vec2>(pos.data(), 2));
  std::vector<Delivery> z;
  record(zero, z);
  zero.send(0, 1, tagged(1));
  EXPECT_TRUE(z.empty());  // never delivered inside send, even with zero latency
  zero.run_until_idle();
  ASSERT_EQ(z.size(), 1u);
  EXPECT_EQ(z[0].time, 0.0);
}

TEST(SimNetwork, UniformLatencyReordersAndStaysWithinBounds) {
  int reordered = 0, in_order = 0;
  for (std::uint64_t seed = 1; seed <= 64; ++seed) {
    SimNetwork net(2, def_with("uniform:0.1:1.0", 0, 0, 10, seed));
    const std::vector<Vec2> pos = {{0, 0}, {1, 0}};
    net.set_positions(pos);
    std::vector<Delivery> got;
    record(net, got);
    net.send(0, 1, tagged(0));
    net.send(0, 1, tagged(1));
    net.run_until_idle();
    ASSERT_EQ(got.size(), 2u);
    for (const Delivery& d : got) {
      EXPECT_GE(d.time, 0.1);
      EXPECT_LE(d.time, 1.0);
    }
    (got[0].msg.ids[0] == 1 ? reordered : in_order) += 1;
  }
  EXPECT_GT(reordered, 0);
  EXPECT_GT(in_order, 0);
}

TEST(SimNetwork, ExpLatencyHasItsMean) {
  SimNetwork net(2, def_with("exp:0.3"));
  const std::vector<Vec2> pos = {{0, 0}, {1, 0}};
  net.set_positions(pos);
  double sum = 0;
  int n = 0;
  net.on_receive(1, [&](const Message&) {
    sum += net.now();
    ++n;
  });
  for (int k = 0; k < 10000; ++k) net.send(0, 1, tagged(k));
  net.run_until_idle();
  ASSERT_EQ(n, 10000);
  EXPECT_NEAR(sum / n, 0.3, 0.3 * 0.05);  // standard error 0.3%
}

TEST(SimNetwork, LossOneDeliversNothingAndCountsEverythingLost) {
  SimNetwork net(4, def_with("uniform:0.1:1.0", 1.0));
  const std::vector<Vec2> pos = {{0, 0}, {1, 0}, {2, 0}, {3, 0}};
  net.set_positions(pos);
  std::vector<Delivery> got;
  record(net, got);
  for (int k = 0; k < 10; ++k) {
    net.send(k % 4, (k + 1) % 4, tagged(k));
    net.broadcast(k % 4, tagged(k));
  }
  EXPECT_TRUE(net.idle());
  net.run_until_idle();
  EXPECT_TRUE(got.empty());
  const TrafficCounts t = net.counters().total;
  EXPECT_EQ(t.sent, 20u);
  EXPECT_EQ(t.links, 10u + 10u * 3u);
  EXPECT_EQ(t.lost, t.links);
  EXPECT_EQ(t.delivered, 0u);
  expect_balanced(t);
}

TEST(SimNetwork, DupOneDeliversEveryMessageExactlyTwice) {
  SimNetwork net(4, def_with("uniform:0.1:1.0", 0.0, 1.0));
  const std::vector<Vec2> pos = {{0, 0}, {1, 0}, {2, 0}, {3, 0}};
  net.set_positions(pos);
  std::vector<Delivery> got;
  record(net, got);
  for (int k = 0; k < 20; ++k) net.send(k % 4, (k + 2) % 4, tagged(k));
  net.broadcast(1, tagged(100));
  net.run_until_idle();
  std::map<std::pair<int, int>, int> copies;  // (tag, receiver) -> deliveries
  for (const Delivery& d : got) ++copies[{d.msg.ids[0], d.to}];
  EXPECT_EQ(copies.size(), 20u + 3u);
  for (const auto& [key, c] : copies) EXPECT_EQ(c, 2) << key.first << " -> " << key.second;
  const TrafficCounts t = net.counters().total;
  EXPECT_EQ(t.duplicated, t.links);
  EXPECT_EQ(t.delivered, 2 * t.links);
  expect_balanced(t);
}

TEST(SimNetwork, SilentRobotsNeitherSendNorReceive) {
  SimNetwork net(3, def_with("const:1"));
  const std::vector<Vec2> pos = {{0, 0}, {1, 0}, {2, 0}};
  net.set_positions(pos);
  std::vector<Delivery> got;
  record(net, got);
  net.set_silent(1, true);
  EXPECT_TRUE(net.silent(1));
  net.send(1, 0, tagged(1));    // ignored, not counted
  net.broadcast(1, tagged(2));  // ignored
  net.send(0, 1, tagged(3));    // unreachable
  net.broadcast(0, tagged(4));  // reaches 2 only
  net.run_until_idle();
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].to, 2);
  EXPECT_EQ(got[0].msg.ids[0], 4);
  EXPECT_EQ(net.counters().robot(1), TrafficCounts{});
  EXPECT_EQ(net.counters().total.sent, 2u);
  EXPECT_EQ(net.counters().total.unreachable, 1u);

  // Going silent while a copy is in flight: dropped at delivery; its own copies still arrive.
  net.set_silent(1, false);
  got.clear();
  net.send(0, 1, tagged(5));
  net.send(1, 2, tagged(6));
  net.set_silent(1, true);
  net.run_until_idle();
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].msg.ids[0], 6);
  EXPECT_EQ(net.counters().at(1, 0).dropped, 1u);
  expect_balanced(net.counters().total);
}

// Broadcast receivers equal the brute-force neighbour set, both below and above the grid size.
TEST(SimNetwork, BroadcastReachesExactlyTheInRangeNeighbours) {
  for (int n : {20, 300}) {
    SimNetwork net(n, def_with("const:1", 0, 0, 10));
    const std::vector<Vec2> pos = random_team(n, 4.0 * std::sqrt(static_cast<double>(n)), 7);
    net.set_positions(pos);
    net.set_silent(3, true);
    std::vector<Delivery> got;
    record(net, got);
    for (int from = 0; from < n; ++from) {
      got.clear();
      net.broadcast(from, tagged(from));
      net.run_until_idle();
      std::vector<int> expect;
      if (from != 3)
        for (int k = 0; k < n; ++k)
          if (k != from && k != 3 &&
              within<2>(pos[static_cast<std::size_t>(from)], pos[static_cast<std::size_t>(k)],
                        10.0))
            expect.push_back(k);
      std::vector<int> actual;
      for (const Delivery& d : got) {
        actual.push_back(d.to);
        EXPECT_EQ(d.msg.sender, from);
        EXPECT_EQ(d.msg.receiver, kBroadcast);
      }
      EXPECT_EQ(actual, expect) << "n " << n << " from " << from;  // ties: ascending ids
    }
  }
}

TEST(SimNetwork, LossRateOverTenThousandMessages) {
  SimNetwork net(2, def_with("uniform:0.1:1.0", 0.2, 0, 10, 42));
  const std::vector<Vec2> pos = {{0, 0}, {1, 0}};
  net.set_positions(pos);
  int received = 0;
  net.on_receive(1, [&](const Message&) { ++received; });
  for (int k = 0; k < 10000; ++k) net.send(0, 1, tagged(k));
  net.run_until_idle();
  const TrafficCounts t = net.counters().total;
  EXPECT_EQ(t.lost + t.delivered, 10000u);
  EXPECT_EQ(t.delivered, static_cast<std::uint64_t>(received));
  // Standard deviation 0.004: +-0.015 is about 3.7 sigma (and deterministic for the seed).
  EXPECT_NEAR(static_cast<double>(t.lost) / 10000.0, 0.2, 0.015);
}

// Loss and dup use their own draws: survivors keep their latencies when the loss rate changes.
TEST(SimNetwork, LossDoesNotShiftSurvivorLatencies) {
  auto run = [](double loss) {
    SimNetwork net(2, def_with("exp:0.3", loss, 0, 10, 5));
    const std::vector<Vec2> pos = {{0, 0}, {1, 0}};
    net.set_positions(pos);
    std::map<int, double> at;
    net.on_receive(1, [&](const Message& m) { at[m.ids[0]] = net.now(); });
    for (int k = 0; k < 200; ++k) net.send(0, 1, tagged(k));
    net.run_until_idle();
    return at;
  };
  const auto all = run(0.0), some = run(0.5);
  EXPECT_LT(some.size(), all.size());
  EXPECT_GT(some.size(), 0u);
  for (const auto& [tag, t] : some) EXPECT_EQ(t, all.at(tag));
}

TEST(SimNetwork, CountersAddUp) {
  const int n = 30;
  SimNetwork net(n, def_with("uniform:0.1:2.0", 0.3, 0.3, 10, 9));
  const std::vector<Vec2> pos = random_team(n, 15.0, 3);
  net.set_positions(pos);
  std::map<std::tuple<int, int, std::uint64_t>, std::uint64_t> handled;  // (robot, stage, epoch)
  for (int r = 0; r < n; ++r)
    net.on_receive(r, [&, r](const Message& m) { ++handled[{r, m.stage, m.epoch}]; });
  Rng rng(11);
  std::map<std::pair<int, int>, std::uint64_t> sent;  // (robot, stage) -> transmissions
  std::uint64_t sends = 0, broadcasts = 0;
  for (int k = 0; k < 2000; ++k) {
    const int from = static_cast<int>(rng.below(n));
    const auto stage = static_cast<std::uint8_t>(rng.below(3));
    const std::uint64_t epoch = 5 + rng.below(3);
    if (k == 1000) net.set_silent(4, true);  // some copies to 4 are in flight: dropped
    if (net.silent(from)) continue;
    if (rng.below(4) == 0) {
      net.broadcast(from, tagged(k, stage, epoch));
      ++broadcasts;
    } else {
      int to = static_cast<int>(rng.below(n - 1));
      if (to >= from) ++to;
      net.send(from, to, tagged(k, stage, epoch));
      ++sends;
    }
    ++sent[{from, stage}];
    if (k % 100 == 99) net.step_until(net.now() + 0.5);
  }
  net.run_until_idle();
  const NetworkCounters& c = net.counters();
  EXPECT_EQ(c.robots, n);
  EXPECT_EQ(c.total.sent, sends + broadcasts);
  EXPECT_GT(c.total.lost, 0u);
  EXPECT_GT(c.total.duplicated, 0u);
  EXPECT_GT(c.total.unreachable, 0u);
  EXPECT_GT(c.total.dropped, 0u);
  expect_balanced(c.total);

  TrafficCounts by_stage, by_epoch, by_robot;
  for (int s = 0; s < 3; ++s) {
    expect_balanced(c.stage(s));
    by_stage += c.stage(s);
  }
  EXPECT_EQ(c.by_stage.size(), 3u);
  for (int r = 0; r < n; ++r) by_robot += c.robot(r);
  ASSERT_EQ(c.by_epoch.size(), 3u);
  for (const EpochCounts& e : c.by_epoch) {
    expect_balanced(e.counts);
    EXPECT_EQ(c.epoch(e.epoch), e.counts);
    by_epoch += e.counts;
  }
  EXPECT_EQ(c.by_epoch[0].epoch, 5u);
  EXPECT_EQ(c.epoch(99), TrafficCounts{});
  EXPECT_EQ(by_stage, c.total);
  EXPECT_EQ(by_epoch, c.total);
  EXPECT_EQ(by_robot, c.total);

  // Per robot and stage: transmissions at the sender, deliveries at the receiver.
  std::uint64_t handled_total = 0;
  for (int r = 0; r < n; ++r)
    for (int s = 0; s < 3; ++s) {
      const auto it = sent.find({r, s});
      EXPECT_EQ(c.at(r, s).sent, it == sent.end() ? 0u : it->second);
      std::uint64_t h = 0;
      for (std::uint64_t e = 5; e < 8; ++e) {
        const auto jt = handled.find({r, s, e});
        h += jt == handled.end() ? 0 : jt->second;
      }
      EXPECT_EQ(c.at(r, s).delivered, h);
      handled_total += h;
    }
  EXPECT_EQ(handled_total, c.total.delivered);
  EXPECT_GE(c.first_send_ms, 0.0);
  EXPECT_EQ(c.last_idle_ms, net.now());

  net.reset_counters();
  EXPECT_EQ(net.counters().total, TrafficCounts{});
  EXPECT_TRUE(net.counters().by_stage.empty());
  EXPECT_TRUE(net.counters().by_epoch.empty());
  EXPECT_EQ(net.counters().first_send_ms, -1.0);
  EXPECT_EQ(net.counters().last_idle_ms, net.now());
  EXPECT_EQ(net.counters().at(0, 0), TrafficCounts{});
}

// A flood where every receiver answers once: time to converge is first send -> last delivery,
// and a flood that is all lost goes idle at its send time.
TEST(SimNetwork, IdleTimeAndHandlerReplies) {
  SimNetwork net(3, def_with("const:1"));
  const std::vector<Vec2> pos = {{0, 0}, {6, 0}, {12, 0}};  // a path: 0 - 1 - 2
  net.set_positions(pos);
  std::vector<Delivery> got;
  for (int r = 0; r < 3; ++r)
    net.on_receive(r, [&, r](const Message& m) {
      got.push_back({net.now(), r, m});
      if (m.ids[0] < 2) net.broadcast(r, tagged(m.ids[0] + 1));
    });
  net.step_until(3.0);
  net.broadcast(1, tagged(0));  // hop 0 -> 0, 2; they re-broadcast hop 1; then hop 2
  EXPECT_EQ(net.run_until_idle(), RunStatus::Idle);
  // hop 0: 2 deliveries at 4; hop 1: 0 and 2 reach 1 at 5; hop 2: 1 broadcasts twice -> 4 at 6.
  ASSERT_EQ(got.size(), 8u);
  EXPECT_EQ(got.back().time, 6.0);
  EXPECT_EQ(net.counters().first_send_ms, 3.0);
  EXPECT_EQ(net.counters().last_idle_ms, 6.0);

  // Ping-pong forever: the event limit stops it.
  SimNetwork pp(2, def_with("const:1"));
  pp.set_positions(std::span<const Vec2>(pos.data(), 2));
  pp.on_receive(0, [&](const Message& m) { pp.send(0, 1, m); });
  pp.on_receive(1, [&](const Message& m) { pp.send(1, 0, m); });
  pp.send(0, 1, tagged(0));
  EXPECT_EQ(pp.run_until_idle(100), RunStatus::EventLimit);
  EXPECT_EQ(pp.counters().total.delivered, 100u);
  EXPECT_EQ(pp.now(), 100.0);
  EXPECT_EQ(pp.in_flight(), 1u);

  SimNetwork lossy(2, def_with("const:1", 1.0));
  lossy.set_positions(std::span<const Vec2>(pos.data(), 2));
  lossy.step_until(7.0);
  lossy.send(0, 1, tagged(0));
  EXPECT_EQ(lossy.counters().last_idle_ms, 7.0);
}

TEST(SimNetwork, StepUntilDeliversOnlyWhatIsDue) {
  SimNetwork net(2, def_with("const:1"));
  const std::vector<Vec2> pos = {{0, 0}, {1, 0}};
  net.set_positions(pos);
  std::vector<Delivery> got;
  record(net, got);
  net.send(0, 1, tagged(0));
  net.step_until(0.5);
  net.send(0, 1, tagged(1));
  net.step_until(1.0);  // the first is due at exactly 1.0
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(net.in_flight(), 1u);
  net.step_until(1.25);
  EXPECT_EQ(got.size(), 1u);
  EXPECT_EQ(net.now(), 1.25);
  net.step_until(10);
  ASSERT_EQ(got.size(), 2u);
  EXPECT_EQ(got[1].time, 1.5);
  EXPECT_EQ(net.now(), 10.0);
}

// Timers share the (time, sequence) order with deliveries: a timer and a delivery due at the
// same time fire in the order they were scheduled; a timer in the past fires at now(); timers
// may schedule timers and send; run_until_idle waits for pending timers.
TEST(SimNetwork, TimersInterleaveWithDeliveriesInScheduleOrder) {
  SimNetwork net(2, def_with("const:1"));
  const std::vector<Vec2> pos = {{0, 0}, {1, 0}};
  net.set_positions(pos);
  std::vector<std::pair<double, std::string>> trace;
  net.on_receive(1, [&](const Message& m) { trace.emplace_back(net.now(), "msg" + std::to_string(m.ids[0])); });
  net.send(0, 1, tagged(0));  // due at 1.0, seq before the timer below
  net.call_at(1.0, [&] { trace.emplace_back(net.now(), "t1"); });
  net.call_at(0.5, [&] {
    trace.emplace_back(net.now(), "t0");
    net.send(0, 1, tagged(1));                                   // due at 1.5
    net.call_at(0.25, [&] { trace.emplace_back(net.now(), "past"); });  // fires at 0.5
  });
  EXPECT_FALSE(net.idle());
  EXPECT_EQ(net.pending_timers(), 2u);
  EXPECT_EQ(net.run_until_idle(), RunStatus::Idle);
  const std::vector<std::pair<double, std::string>> want = {
      {0.5, "t0"}, {0.5, "past"}, {1.0, "msg0"}, {1.0, "t1"}, {1.5, "msg1"}};
  EXPECT_EQ(trace, want);
  EXPECT_TRUE(net.idle());
  net.call_at(3.0, [&] { trace.emplace_back(net.now(), "late"); });
  net.step_until(2.0);
  EXPECT_EQ(trace.size(), want.size());
  net.step_until(3.0);
  ASSERT_EQ(trace.size(), want.size() + 1);
  EXPECT_EQ(trace.back().first, 3.0);
}

TEST(SimNetwork, ParsesLatencyTexts) {
  EXPECT_EQ(parse_latency("const:0.5"), (Latency{LatencyKind::Const, 0.5, 0.0}));
  EXPECT_EQ(parse_latency("const:0"), (Latency{LatencyKind::Const, 0.0, 0.0}));
  EXPECT_EQ(parse_latency("uniform:0.1:1.0"), (Latency{LatencyKind::Uniform, 0.1, 1.0}));
  EXPECT_EQ(parse_latency("uniform:1:1"), (Latency{LatencyKind::Uniform, 1.0, 1.0}));
  EXPECT_EQ(parse_latency("exp:0.3"), (Latency{LatencyKind::Exp, 0.3, 0.0}));
  for (const char* s : {"const:0.5", "uniform:0.1:1", "exp:0.3", "uniform:0:1e-07"})
    EXPECT_EQ(to_string(parse_latency(s)), s);
  EXPECT_EQ(to_string(SimNetworkDef{}.latency), "uniform:0.1:1");
}

TEST(SimNetwork, RejectsBadLatencyTexts) {
  const std::pair<const char*, const char*> bad[] = {
      {"uniform:2:1", "--latency: expected 0 <= LO <= HI in 'uniform:LO:HI', got 'uniform:2:1'"},
      {"foo",
       "--latency: expected a latency 'const:MS', 'uniform:LO:HI' or 'exp:MEAN' (milliseconds), "
       "got 'foo'"},
      {"exp:-1", "--latency: expected MEAN > 0 in 'exp:MEAN', got 'exp:-1'"},
      {"uniform:0.1", "--latency: expected 'uniform:LO:HI' with two values, got 'uniform:0.1'"},
      {"const:abc", "--latency: expected a number for MS in 'const:MS', got 'abc'"},
      {"uniform:-1:1", "--latency: expected 0 <= LO <= HI in 'uniform:LO:HI', got 'uniform:-1:1'"},
      {"const:-0.5", "--latency: expected MS >= 0 in 'const:MS', got 'const:-0.5'"},
      {"exp:0", "--latency: expected MEAN > 0 in 'exp:MEAN', got 'exp:0'"},
      {"exp:inf", "--latency: expected a number for MEAN in 'exp:MEAN', got 'inf'"},
      {"const:1:2", "--latency: expected 'const:MS' with one value, got 'const:1:2'"},
      {"uniform:0.1:", "--latency: expected a number for HI in 'uniform:LO:HI', got ''"},
      {"",
       "--latency: expected a latency 'const:MS', 'uniform:LO:HI' or 'exp:MEAN' "
       "(milliseconds), got ''"},
      {"CONST:1",
       "--latency: expected a latency 'const:MS', 'uniform:LO:HI' or 'exp:MEAN' "
       "(milliseconds), got 'CONST:1'"},
  };
  for (const auto& [text, what] : bad) {
    try {
      parse_latency(text, "--latency");
      ADD_FAILURE() << "accepted '" << text << "'";
    } catch (const InputError& e) {
      EXPECT_STREQ(e.what(), what);
      EXPECT_EQ(e.file, "--latency");
    }
  }
  EXPECT_THROW(parse_latency("uniform:0.1"), InputError);
}

// A multi-hop flood with loss, duplication and reordering; every delivery (time bits, receiver,
// message) is recorded.
std::vector<Delivery> flood_trace(std::uint64_t seed) {
  const int n = 80;
  SimNetwork net(n, def_with("uniform:0.1:1.0", 0.1, 0.1, 10, seed));
  const std::vector<Vec2> pos = random_team(n, 30.0, 17);
  net.set_positions(pos);
  std::vector<Delivery> trace;
  for (int r = 0; r < n; ++r)
    net.on_receive(r, [&, r](const Message& m) {
      trace.push_back({net.now(), r, m});
      if (m.ids[0] < 2) {
        Message next = m;
        ++next.ids[0];
        next.values[0] = net.now();
        net.broadcast(r, next);
      }
    });
  for (int r = 0; r < n; r += 10) net.broadcast(r, tagged(0, 1, 3));
  net.run_until_idle();
  return trace;
}

TEST(SimNetwork, SameSeedGivesTheSameTraceBitForBit) {
  const auto a = flood_trace(1), b = flood_trace(1), c = flood_trace(2);
  ASSERT_GT(a.size(), 1000u);
  EXPECT_TRUE(a == b);
  EXPECT_FALSE(a == c);
  for (std::size_t i = 1; i < a.size(); ++i) ASSERT_LE(a[i - 1].time, a[i].time);
}

// Manual measurement: --gtest_also_run_disabled_tests --gtest_filter='*Throughput*'.
}  // namespace
}  // namespace ripsnav
