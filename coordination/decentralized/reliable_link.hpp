// ReliableLink: stop-and-retry ARQ (automatic repeat request) as a decorator of a Transport. The
// runtime of the decentralized stages talks to a ReliableLink as it would to any Transport; the
// link adds acknowledgments, re-sends and duplicate suppression on top of the best-effort inner
// transport (SimNetwork in tests, DDS later), so the stages do not each build their own.
//
// Wire use. The link reserves two slots of every Message it carries; the runtime must leave them
// 0 (checked on every send):
//   ids[6]  header: bits 0-1 kind (0 plain pass-through, 1 reliable data, 2 ack),
//           bit 2 "sent with broadcast_to", bits 3-30 the sender's floor (below)
//   ids[7]  sequence number of the data (acks echo it), per sender, 1, 2, 3, ...
// Both are set back to 0 before a message reaches the upper handler, and a broadcast_to message
// reaches it with receiver == kBroadcast however its copy travelled (the first broadcast or a
// unicast re-send), so the upper layer sees exactly what it sent.
//
// Why a floor: sequence numbers are per sender, not per (sender, receiver), because one
// broadcast_to message goes to many receivers under one number. A receiver therefore sees gaps
// (numbers addressed to others) and a plain "highest contiguous" window would never advance. Each
// data message carries the sender's floor: its lowest sequence number still pending (not yet
// acked by every listed receiver, given up or cancelled). Everything below the floor is finished
// at the sender and is never re-sent, so the receiver may forget it: per (receiver, sender) it
// keeps max(contiguous, floor - 1) plus the small sorted set of numbers received above it. The
// set holds at most the numbers received while an older message of that sender is pending, which
// is bounded by max_attempts * timeout_ms of traffic.
// Consequence: a late copy of a message whose sender already gave up on it or cancelled it (or
// a copy of a broadcast_to message reaching an unlisted robot after every listed one acked and a
// newer message raised the floor) is dropped as a duplicate. Such copies are best effort anyway.
//
// Protocol.
//  * send(from, to, m): reliable unicast. The message gets the next sequence number of `from` and
//    goes through the inner transport; a timer (TimerService::call_at, the transport's clock)
//    re-sends it every timeout_ms until `to` acks or max_attempts sends have been made, then the
//    link gives up (counter gave_up) one timeout after the last send, i.e. at
//    first send + max_attempts * timeout_ms.
//  * broadcast_to(from, m, receivers): reliable broadcast to a known neighbour set: one inner
//    broadcast (attempt 1 for every listed receiver), then every timeout_ms a unicast re-send to
//    each listed receiver that has not acked yet, up to max_attempts attempts in all. Unlisted
//    robots that receive it get it delivered too (and ack it; the ack is ignored).
//  * broadcast(from, m): plain best-effort pass-through (neighbour discovery: receivers unknown).
//  * Receiver: every reliable data copy is acked (kind 2, unicast back through the inner
//    transport, same epoch and stage as the data so traffic counters attribute acks to the
//    stage); only the first copy of each (sender, seq) is delivered. Acks are not acked; acks for
//    unknown or finished sequence numbers are ignored.
//  * cancel_before(epoch): stops re-sending pending messages of older epochs (the runtime ignores
//    old epochs anyway). Timers of acked, given-up or cancelled messages fire and do nothing, so a
//    SimNetwork run always becomes idle.
//  * enabled == false: send, broadcast and broadcast_to are the inner send, broadcast and
//    multicast (no header, no sequence numbers, no acks, no timers): lossless runs count only
//    protocol messages.
//
// No randomness of its own: over SimNetwork a run is reproducible bit for bit. Upper handlers may
// call send, broadcast and broadcast_to from inside a delivery (not on_receive, as for any
// Transport). Timers and inner handlers refer to the link: keep it alive while the inner transport
// may still deliver or fire its timers (the destructor unregisters the inner handlers; timers that
// fire after destruction do nothing).
#pragma once
#include <cstdint>
#include <map>
#include <memory>
#include <span>
#include <unordered_map>
#include <vector>

#include "coordination/mission/transport.hpp"

namespace ripsnav {

struct ReliableDef {
  bool enabled = true;
  double timeout_ms = 2.0;  // re-send period, in the transport's clock; > 0
  int max_attempts = 30;    // sends per message (and per listed receiver) before giving up; >= 1
};

// Per robot. Sender side: resent, gave_up, cancelled; receiver side: acks_sent,
// duplicates_dropped. For every receiver: acks_sent == first copies + duplicates_dropped.
struct ReliableCounts {
  std::uint64_t resent = 0;              // re-send transmissions (each unicast re-send counts)
  std::uint64_t gave_up = 0;             // messages abandoned with a listed receiver unacked
  std::uint64_t cancelled = 0;           // pending messages dropped by cancel_before
  std::uint64_t acks_sent = 0;           // one per reliable data copy received
  std::uint64_t duplicates_dropped = 0;  // data copies not delivered (already seen or abandoned)

  ReliableCounts& operator+=(const ReliableCounts& o);
  friend bool operator==(const ReliableCounts&, const ReliableCounts&) = default;
};

class ReliableLink final : public Transport {
 public:
  // Registers the link's handler on `inner` for every robot (replacing any). `inner` and `timers`
  // must outlive the link. Asserts a valid def.
  ReliableLink(Transport& inner, TimerService& timers, const ReliableDef& def = {});
  ~ReliableLink() override;
  ReliableLink(const ReliableLink&) = delete;
  ReliableLink& operator=(const ReliableLink&) = delete;

  int robots() const override { return inner_.robots(); }
  void send(int from, int to, const Message& msg) override;
  void broadcast(int from, const Message& msg) override;
  // Reliable to `receivers` (ascending or not, duplicates ignored, not `from`).
  void broadcast_to(int from, const Message& msg, std::span<const int> receivers);
  void on_receive(int robot, Handler handler) override;
  double now() const override { return inner_.now(); }

  // Stops re-sending pending messages with epoch < `epoch` (counter cancelled).
  void cancel_before(std::uint64_t epoch);

  // Reliable messages not yet acked by every listed receiver, given up or cancelled.
  std::size_t pending() const { return pending_.size(); }
  const ReliableCounts& counts(int robot) const;
  ReliableCounts total() const;
  const ReliableDef& def() const { return def_; }

 private:
  struct Pending {
    Message msg;                // as sent, header included (the floor is refreshed per send)
    std::vector<int> waiting;   // listed receivers that have not acked, ascending
    int attempts = 0;           // sends made (the first broadcast counts for every receiver)
  };
  // Per (receiver, sender): every seq <= contiguous is finished, plus those in `above`.
  struct Window {
    std::int32_t contiguous = 0;
    std::vector<std::int32_t> above;  // ascending, all > contiguous + 1
  };

  static std::uint64_t key(int robot, std::int32_t seq) {
    return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(robot)) << 32) |
           static_cast<std::uint32_t>(seq);
  }
  void check_robot(int robot) const;
  std::int32_t floor_of(int from, std::int32_t seq) const;
  Message with_header(const Message& msg, std::int32_t kind, bool bcast, std::int32_t seq,
                      std::int32_t floor) const;
  std::int32_t start(int from, const Message& msg, bool bcast, std::vector<int> waiting,
                     Message& out);
  void arm(std::uint64_t k);
  void on_timer(std::uint64_t k);
  void on_inner(int robot, const Message& m);
  ReliableCounts& cnt(int robot) { return counts_[static_cast<std::size_t>(robot)]; }

  Transport& inner_;
  TimerService& timers_;
  ReliableDef def_;
  std::vector<Handler> handlers_;         // upper handlers per robot
  std::vector<std::int32_t> next_seq_;    // per sender
  std::vector<ReliableCounts> counts_;    // per robot
  std::map<std::uint64_t, Pending> pending_;  // by key(sender, seq): ordered, gives the floor
  std::unordered_map<std::uint64_t, Window> windows_;  // by key(receiver, sender)
  std::shared_ptr<ReliableLink*> alive_;  // timers hold a weak_ptr: no-op after destruction
};

}  // namespace ripsnav
