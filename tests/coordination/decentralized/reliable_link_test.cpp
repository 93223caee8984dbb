// ReliableLink over SimNetwork: exact pass-through when disabled, exactly-once delivery with one
// ack per copy and no re-sends on a lossless network, exactly-once delivery under loss and
// duplication (unicast and broadcast_to, unlisted receivers), giving up after exactly
// max_attempts sends, unreachable receivers, cancel_before, handlers that send from a delivery,
// and a bit-identical delivery trace for one seed.
#include "coordination/decentralized/reliable_link.hpp"

#include <gtest/gtest.h>

#include <bit>
#include <map>
#include <tuple>
#include <vector>

#include "coordination/decentralized/sim_network.hpp"

namespace ripsnav {
namespace {

struct Delivery {
  double time = 0;
  int to = -1;
  Message msg;
  bool operator==(const Delivery& o) const {
    return std::bit_cast<std::uint64_t>(time) == std::bit_cast<std::uint64_t>(o.time) &&
           to == o.to && msg == o.msg;
  }
};

// Registers a recording handler on every robot of t.
std::vector<Delivery>& record(Transport& t, std::vector<Delivery>& out) {
  for (int r = 0; r < t.robots(); ++r)
    t.on_receive(r, [&t, &out, r](const Message& m) { out.push_back({t.now(), r, m}); });
  return out;
}

Message tagged(std::int32_t tag, std::uint8_t stage = 0, std::uint64_t epoch = 0) {
  Message m;
  m.ids[0] = tag;
  m.ids[5] = -tag;
  m.values[0] = 0.25 * tag;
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

ReliableDef rdef(double timeout_ms, int max_attempts, bool enabled = true) {
  ReliableDef d;
  d.enabled = enabled;
  d.timeout_ms = timeout_ms;
  d.max_attempts = max_attempts;
  return d;
}

// n robots on a line 1 apart: all within R = 10 of each other for n <= 11.
std::vector<Vec2> line(int n) {
  std::vector<Vec2> p;
  for (int i = 0; i < n; ++i) p.emplace_back(static_cast<double>(i), 0.0);
  return p;
}

// What the upper layer should see for msg sent by `from` to `to` (kBroadcast for broadcasts).
Message stamped(Message msg, int from, int to) {
  msg.sender = from;
  msg.receiver = to;
  return msg;
}

void expect_same_counters(const NetworkCounters& a, const NetworkCounters& b) {
  EXPECT_EQ(a.total, b.total);
  EXPECT_EQ(a.by_stage, b.by_stage);
  ASSERT_EQ(a.by_epoch.size(), b.by_epoch.size());
  for (std::size_t i = 0; i < a.by_epoch.size(); ++i) {
    EXPECT_EQ(a.by_epoch[i].epoch, b.by_epoch[i].epoch);
    EXPECT_EQ(a.by_epoch[i].counts, b.by_epoch[i].counts);
  }
  EXPECT_EQ(a.first_send_ms, b.first_send_ms);
  EXPECT_EQ(a.last_idle_ms, b.last_idle_ms);
}

TEST(ReliableLink, DisabledIsExactlyPassThrough) {
  const SimNetworkDef d = def_with("uniform:0.1:1.0", 0.3, 0.3, 10, 7);
  const std::vector<Vec2> pos = line(6);
  SimNetwork raw(6, d), net(6, d);
  raw.set_positions(pos);
  net.set_positions(pos);
  ReliableLink link(net, net, rdef(2.0, 30, false));
  std::vector<Delivery> want, got;
  record(raw, want);
  record(link, got);
  const std::vector<int> nbrs = {1, 2, 3};
  for (int k = 0; k < 300; ++k) {
    const Message m = tagged(k, static_cast<std::uint8_t>(k % 3), static_cast<std::uint64_t>(k / 50));
    const int from = k % 6;
    if (k % 7 == 0) {
      std::vector<int> to;
      for (const int v : nbrs)
        if (v != from) to.push_back(v);
      raw.multicast(from, m, to);
      link.broadcast_to(from, m, to);  // disabled: one multicast
    } else if (k % 5 == 0) {
      raw.broadcast(from, m);
      link.broadcast(from, m);
    } else {
      raw.send(from, (from + 1 + k % 4) % 6, m);
      link.send(from, (from + 1 + k % 4) % 6, m);
    }
    if (k % 20 == 19) {
      raw.step_until(0.05 * k);
      net.step_until(0.05 * k);
    }
  }
  EXPECT_EQ(net.pending_timers(), 0u);  // no timers at all
  EXPECT_EQ(link.pending(), 0u);
  raw.run_until_idle();
  net.run_until_idle();
  ASSERT_FALSE(want.empty());
  EXPECT_EQ(got, want);
  expect_same_counters(net.counters(), raw.counters());
  EXPECT_EQ(link.total(), ReliableCounts{});
}

TEST(ReliableLink, LosslessDeliversOnceWithOneAckAndNoResends) {
  SimNetwork net(4, def_with("uniform:0.1:1.0", 0, 0, 10, 3));
  net.set_positions(line(4));
  // The longest round trip is below 2 x 1.0 ms: a 2.5 ms timeout never fires with the data
  // still unacked.
  ReliableLink link(net, net, rdef(2.5, 30));
  std::vector<Delivery> got;
  record(link, got);
  std::vector<std::pair<int, Message>> want;  // (receiver, message as the upper layer sees it)
  const std::vector<int> nbrs = {3, 1, 2, 1};  // unsorted, a duplicate: listed once each
  for (int k = 0; k < 100; ++k) {
    const Message m = tagged(k, 2, 5);
    const int to = 1 + k % 3;  // each receiver sees every third sequence number of robot 0
    link.send(0, to, m);
    want.emplace_back(to, stamped(m, 0, to));
    if (k % 10 == 9) {
      const Message b = tagged(1000 + k, 2, 5);
      link.broadcast_to(0, b, std::span<const int>(nbrs));
      for (int r = 1; r <= 3; ++r) want.emplace_back(r, stamped(b, 0, kBroadcast));
    }
    net.step_until(0.3 * (k + 1));
  }
  link.broadcast(2, tagged(5000, 1, 5));  // plain: no seq, no ack
  for (int r : {0, 1, 3}) want.emplace_back(r, stamped(tagged(5000, 1, 5), 2, kBroadcast));
  EXPECT_EQ(net.run_until_idle(), RunStatus::Idle);

  std::multimap<int, Message> by_receiver;
  for (const Delivery& d : got) {
    EXPECT_EQ(d.msg.ids[6], 0);
    EXPECT_EQ(d.msg.ids[7], 0);
    by_receiver.emplace(d.to, d.msg);
  }
  ASSERT_EQ(got.size(), want.size());
  for (const auto& [r, m] : want) {
    const auto [lo, hi] = by_receiver.equal_range(r);
    int n = 0;
    for (auto it = lo; it != hi; ++it) n += it->second == m;
    EXPECT_EQ(n, 1) << "receiver " << r << " tag " << m.ids[0];
  }

  const ReliableCounts t = link.total();
  EXPECT_EQ(t.resent, 0u);
  EXPECT_EQ(t.gave_up, 0u);
  EXPECT_EQ(t.cancelled, 0u);
  EXPECT_EQ(t.duplicates_dropped, 0u);
  EXPECT_EQ(t.acks_sent, 130u);  // 100 unicasts + 10 broadcasts x 3 receivers
  EXPECT_EQ(link.pending(), 0u);
  EXPECT_TRUE(net.idle());
  // Acks carry the data's epoch and stage, from the receiver.
  const NetworkCounters& c = net.counters();
  EXPECT_EQ(c.at(0, 2).sent, 110u);
  for (int r = 1; r <= 3; ++r) {
    EXPECT_EQ(c.at(r, 2).sent, link.counts(r).acks_sent);
    EXPECT_EQ(c.at(r, 2).sent, 100u / 3 + (r == 1 ? 1u : 0u) + 10u);
  }
  EXPECT_EQ(c.epoch(5).sent, 110u + 130u + 1u);
  EXPECT_EQ(c.total.lost, 0u);
}

TEST(ReliableLink, DuplicatesAreDroppedAcrossSequenceGaps) {
  // dup = 1: every copy arrives twice; receivers see every third seq of robot 0 (gaps).
  SimNetwork net(4, def_with("uniform:0.1:1.0", 0, 1.0, 10, 5));
  net.set_positions(line(4));
  ReliableLink link(net, net, rdef(2.5, 30));
  std::vector<Delivery> got;
  record(link, got);
  for (int k = 0; k < 90; ++k) link.send(0, 1 + k % 3, tagged(k));
  net.run_until_idle();
  ASSERT_EQ(got.size(), 90u);
  std::map<int, int> seen;
  for (const Delivery& d : got) {
    EXPECT_EQ(d.to, 1 + d.msg.ids[0] % 3);
    ++seen[d.msg.ids[0]];
  }
  EXPECT_EQ(seen.size(), 90u);
  const ReliableCounts t = link.total();
  EXPECT_EQ(t.duplicates_dropped, 90u);
  EXPECT_EQ(t.acks_sent, 180u);
  EXPECT_EQ(t.resent, 0u);
  EXPECT_EQ(link.pending(), 0u);
}

class ReliableLinkLossy : public ::testing::TestWithParam<double> {};

TEST_P(ReliableLinkLossy, EveryMessageDeliveredExactlyOnce) {
  const double loss = GetParam();
  // Robots 0..5 and an unlisted 6, all within range.
  SimNetwork net(7, def_with("uniform:0.1:1.0", loss, 0.3, 10, 11));
  net.set_positions(line(7));
  ReliableLink link(net, net, rdef(2.5, 60));
  std::vector<Delivery> got;
  record(link, got);
  const std::vector<int> nbrs = {1, 2, 3, 4, 5};
  constexpr int kUnicasts = 1000, kBroadcasts = 50;
  for (int k = 0; k < kUnicasts; ++k) {
    const int from = k % 2;  // both directions between robots 0 and 1
    link.send(from, 1 - from, tagged(k, 1, 3));
    if (k % 20 == 0) {
      link.broadcast_to(0, tagged(100000 + k / 20, 4, 3), std::span<const int>(nbrs));
      net.step_until(0.1 * k);
    }
  }
  EXPECT_GT(link.pending(), 0u);
  EXPECT_EQ(net.run_until_idle(), RunStatus::Idle);
  EXPECT_EQ(link.pending(), 0u);
  EXPECT_TRUE(net.idle());

  // (receiver, tag) -> copies delivered to the upper layer.
  std::map<std::pair<int, int>, int> n;
  std::vector<std::uint64_t> up(7, 0);
  for (const Delivery& d : got) {
    ++n[{d.to, d.msg.ids[0]}];
    ++up[static_cast<std::size_t>(d.to)];
    const bool bcast = d.msg.ids[0] >= 100000;
    EXPECT_EQ(d.msg, stamped(tagged(d.msg.ids[0], bcast ? 4 : 1, 3), bcast ? 0 : 1 - d.to,
                             bcast ? kBroadcast : d.to));
  }
  for (int k = 0; k < kUnicasts; ++k) EXPECT_EQ((n[{1 - k % 2, k}]), 1) << "unicast " << k;
  for (int b = 0; b < kBroadcasts; ++b)
    for (int r : nbrs) EXPECT_EQ((n[{r, 100000 + b}]), 1) << "broadcast " << b << " to " << r;
  std::size_t unlisted = 0;
  for (int b = 0; b < kBroadcasts; ++b) {
    EXPECT_LE((n[{6, 100000 + b}]), 1);  // best effort, but never twice
    unlisted += static_cast<std::size_t>(n[{6, 100000 + b}]);
  }
  EXPECT_GT(unlisted, 0u);
  // Nothing else was delivered (the lookups above inserted every expected key).
  EXPECT_EQ(n.size(), static_cast<std::size_t>(kUnicasts + 6 * kBroadcasts));

  // Every data copy received is acked and either delivered or dropped as a duplicate.
  for (int r = 0; r < 7; ++r)
    EXPECT_EQ(link.counts(r).acks_sent, up[static_cast<std::size_t>(r)] +
                                            link.counts(r).duplicates_dropped)
        << "robot " << r;
  const ReliableCounts t = link.total();
  EXPECT_GT(t.resent, 0u);
  EXPECT_GT(t.duplicates_dropped, 0u);
  EXPECT_EQ(t.cancelled, 0u);
  if (loss <= 0.2) {
    EXPECT_EQ(t.gave_up, 0u);
  }
  EXPECT_GT(net.counters().total.lost, 0u);
  EXPECT_GT(net.counters().total.duplicated, 0u);
}

INSTANTIATE_TEST_SUITE_P(Loss, ReliableLinkLossy, ::testing::Values(0.2, 0.5));

TEST(ReliableLink, TotalLossGivesUpAfterExactlyMaxAttemptsSends) {
  SimNetwork net(6, def_with("uniform:0.1:1.0", 1.0, 0, 10, 2));
  net.set_positions(line(6));
  ReliableLink link(net, net, rdef(2.0, 7));
  std::vector<Delivery> got;
  record(link, got);
  for (int k = 0; k < 20; ++k) link.send(0, 1, tagged(k, 1));
  const std::vector<int> nbrs = {1, 2, 3, 4, 5};
  link.broadcast_to(2, tagged(99, 3), std::span<const int>(nbrs.data() + 2, 1));  // to 3
  link.broadcast_to(1, tagged(98, 2), std::span<const int>(nbrs).subspan(1));  // to 2, 3, 4, 5
  EXPECT_EQ(link.pending(), 22u);
  EXPECT_EQ(net.run_until_idle(), RunStatus::Idle);
  EXPECT_TRUE(got.empty());
  const NetworkCounters& c = net.counters();
  EXPECT_EQ(c.at(0, 1).sent, 20u * 7u);
  EXPECT_EQ(c.at(2, 3).sent, 7u);            // 1 broadcast + 6 unicast re-sends
  EXPECT_EQ(c.at(1, 2).sent, 1u + 6u * 4u);  // 1 broadcast + 6 rounds to 4 receivers
  EXPECT_EQ(c.total.sent, 140u + 7u + 25u);
  EXPECT_EQ(link.counts(0).gave_up, 20u);
  EXPECT_EQ(link.counts(0).resent, 20u * 6u);
  EXPECT_EQ(link.counts(1).gave_up, 1u);
  EXPECT_EQ(link.counts(1).resent, 24u);
  EXPECT_EQ(link.counts(2).gave_up, 1u);
  EXPECT_EQ(link.total().acks_sent, 0u);
  EXPECT_EQ(link.pending(), 0u);
  // Sends at 0, 2, ..., 12 ms; the timer after the 7th send gives up at 14 ms.
  EXPECT_EQ(net.now(), 14.0);
}

TEST(ReliableLink, UnreachableReceiverGivesUpAndTheRunBecomesIdle) {
  SimNetwork net(2, def_with("const:1", 0, 0, 10));
  std::vector<Vec2> pos = {{0, 0}, {5, 0}};
  net.set_positions(pos);
  ReliableLink link(net, net, rdef(3.0, 5));
  std::vector<Delivery> got;
  record(link, got);
  link.send(0, 1, tagged(1));
  pos[1] = Vec2(50, 0);  // leaves while the first copy is in flight
  net.set_positions(pos);
  link.send(0, 1, tagged(2));
  EXPECT_EQ(net.run_until_idle(100000), RunStatus::Idle);
  EXPECT_TRUE(net.idle());
  ASSERT_EQ(got.size(), 1u);  // the copy in flight arrives; its ack cannot
  EXPECT_EQ(got[0].msg.ids[0], 1);
  const TrafficCounts r0 = net.counters().robot(0), r1 = net.counters().robot(1);
  EXPECT_EQ(r0.sent, 10u);
  EXPECT_EQ(r0.links, 1u);
  EXPECT_EQ(r0.unreachable, 9u);
  EXPECT_EQ(r1.sent, 1u);  // the ack
  EXPECT_EQ(r1.unreachable, 1u);
  EXPECT_EQ(link.counts(0).gave_up, 2u);
  EXPECT_EQ(link.counts(0).resent, 8u);
  EXPECT_EQ(link.counts(1).acks_sent, 1u);
  EXPECT_EQ(link.pending(), 0u);
  EXPECT_EQ(net.now(), 15.0);
}

TEST(ReliableLink, CancelBeforeStopsResends) {
  SimNetwork net(2, def_with("const:0.5", 1.0));
  net.set_positions(line(2));
  ReliableLink link(net, net, rdef(2.0, 30));
  for (int k = 0; k < 3; ++k) link.send(0, 1, tagged(k, 0, 1));
  for (int k = 0; k < 2; ++k) link.send(1, 0, tagged(10 + k, 0, 2));
  net.step_until(5.0);  // sends at 0, 2 and 4 ms
  EXPECT_EQ(net.counters().epoch(1).sent, 9u);
  EXPECT_EQ(net.counters().epoch(2).sent, 6u);
  link.cancel_before(1);  // nothing older than epoch 1
  EXPECT_EQ(link.pending(), 5u);
  link.cancel_before(2);
  EXPECT_EQ(link.pending(), 2u);
  EXPECT_EQ(link.counts(0).cancelled, 3u);
  EXPECT_EQ(net.run_until_idle(), RunStatus::Idle);
  EXPECT_EQ(net.counters().epoch(1).sent, 9u);  // no more re-sends of epoch 1
  EXPECT_EQ(net.counters().epoch(2).sent, 60u);
  EXPECT_EQ(link.counts(0).gave_up, 0u);
  EXPECT_EQ(link.counts(1).gave_up, 2u);
  EXPECT_EQ(link.counts(0).resent, 6u);
  EXPECT_EQ(link.pending(), 0u);
}

// A lossy ping-pong chain (each delivery triggers the next send from inside the handler) plus
// background unicasts and broadcast_to; returns the upper layer's delivery trace.
std::vector<Delivery> lossy_run(std::uint64_t seed, ReliableCounts* counts = nullptr,
                                TrafficCounts* traffic = nullptr) {
  SimNetwork net(5, def_with("exp:0.4", 0.3, 0.2, 10, seed));
  net.set_positions(line(5));
  ReliableLink link(net, net, rdef(1.5, 40));
  std::vector<Delivery> got;
  const std::vector<int> nbrs = {0, 2, 3};
  for (int r = 0; r < 5; ++r)
    link.on_receive(r, [&, r](const Message& m) {
      got.push_back({link.now(), r, m});
      const int tag = m.ids[0];
      if (r <= 1 && m.sender <= 1 && tag < 200) link.send(r, 1 - r, tagged(tag + 1, 1, 0));
      if (r == 1 && tag % 50 == 0) link.broadcast_to(1, tagged(10000 + tag, 2, 0), nbrs);
    });
  link.send(0, 1, tagged(0, 1, 0));
  for (int k = 0; k < 40; ++k) link.send(2 + k % 3, 2 + (k + 1) % 3, tagged(20000 + k, 3, 0));
  // A bound: delivered duplicates would make the chain branch without end.
  EXPECT_EQ(net.run_until_idle(1'000'000), RunStatus::Idle);
  EXPECT_EQ(link.pending(), 0u);
  if (counts) *counts = link.total();
  if (traffic) *traffic = net.counters().total;
  return got;
}

TEST(ReliableLink, HandlersMaySendFromADelivery) {
  ReliableCounts c;
  const std::vector<Delivery> got = lossy_run(21, &c);
  std::vector<int> chain;
  std::map<int, int> other;
  for (const Delivery& d : got) {
    const int tag = d.msg.ids[0];
    if (tag <= 200) {
      EXPECT_EQ(d.to, 1 - tag % 2);
      chain.push_back(tag);
    } else {
      ++other[tag * 8 + d.to];
    }
  }
  ASSERT_EQ(chain.size(), 201u);  // the chain never breaks: every link delivered exactly once
  for (int k = 0; k <= 200; ++k) EXPECT_EQ(chain[static_cast<std::size_t>(k)], k);
  for (const auto& [key, n] : other) EXPECT_EQ(n, 1) << key;
  EXPECT_EQ(c.gave_up, 0u);
  EXPECT_GT(c.resent, 0u);
}

TEST(ReliableLink, SameSeedGivesTheSameTraceBitForBit) {
  ReliableCounts ca, cb, cc;
  TrafficCounts ta, tb, tc;
  const std::vector<Delivery> a = lossy_run(77, &ca, &ta);
  const std::vector<Delivery> b = lossy_run(77, &cb, &tb);
  ASSERT_FALSE(a.empty());
  EXPECT_EQ(a, b);
  EXPECT_EQ(ca, cb);
  EXPECT_EQ(ta, tb);
  const std::vector<Delivery> c = lossy_run(78, &cc, &tc);
  EXPECT_NE(a, c);
}

}  // namespace
}  // namespace ripsnav
