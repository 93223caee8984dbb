#include "coordination/decentralized/reliable_link.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

#include "geometry/assert.hpp"

namespace ripsnav {
namespace {

constexpr std::int32_t kPlain = 0, kData = 1, kAck = 2;
constexpr std::int32_t kKindMask = 3;
constexpr std::int32_t kBcastBit = 4;
constexpr int kFloorShift = 3;
// Sequence numbers and floors must fit the 28 header bits above the kind and broadcast bits.
constexpr std::int32_t kMaxSeq = (std::int32_t{1} << (31 - kFloorShift)) - 1;

void check_reserved(const Message& msg) {
  RIPSNAV_ASSERT(msg.ids[6] == 0 && msg.ids[7] == 0,
                 "ids[6] and ids[7] are reserved by ReliableLink and must be 0");
}

}  // namespace

ReliableCounts& ReliableCounts::operator+=(const ReliableCounts& o) {
  resent += o.resent;
  gave_up += o.gave_up;
  cancelled += o.cancelled;
  acks_sent += o.acks_sent;
  duplicates_dropped += o.duplicates_dropped;
  return *this;
}

ReliableLink::ReliableLink(Transport& inner, TimerService& timers, const ReliableDef& def)
    : inner_(inner), timers_(timers), def_(def), alive_(std::make_shared<ReliableLink*>(this)) {
  RIPSNAV_ASSERT(std::isfinite(def.timeout_ms) && def.timeout_ms > 0, "timeout_ms must be > 0");
  RIPSNAV_ASSERT(def.max_attempts >= 1, "max_attempts must be >= 1");
  const auto n = static_cast<std::size_t>(inner.robots());
  handlers_.resize(n);
  next_seq_.assign(n, 1);
  counts_.resize(n);
  for (int r = 0; r < inner.robots(); ++r)
    inner_.on_receive(r, [this, r](const Message& m) { on_inner(r, m); });
}

ReliableLink::~ReliableLink() {
  for (int r = 0; r < inner_.robots(); ++r) inner_.on_receive(r, {});
}

void ReliableLink::check_robot(int robot) const {
  RIPSNAV_ASSERT(robot >= 0 && static_cast<std::size_t>(robot) < handlers_.size(),
                 "robot id out of range");
}

void ReliableLink::on_receive(int robot, Handler handler) {
  check_robot(robot);
  handlers_[static_cast<std::size_t>(robot)] = std::move(handler);
}

const ReliableCounts& ReliableLink::counts(int robot) const {
  check_robot(robot);
  return counts_[static_cast<std::size_t>(robot)];
}

ReliableCounts ReliableLink::total() const {
  ReliableCounts t;
  for (const ReliableCounts& c : counts_) t += c;
  return t;
}

std::int32_t ReliableLink::floor_of(int from, std::int32_t seq) const {
  // The lowest pending seq of `from` (pending_ is ordered by (sender, seq)); with nothing
  // pending, everything issued so far is finished. Never above the message's own seq.
  std::int32_t low = next_seq_[static_cast<std::size_t>(from)];
  const auto it = pending_.lower_bound(key(from, 0));
  if (it != pending_.end() && (it->first >> 32) == static_cast<std::uint32_t>(from))
    low = static_cast<std::int32_t>(it->first & 0xffffffffu);
  return std::min(low, seq);
}

Message ReliableLink::with_header(const Message& msg, std::int32_t kind, bool bcast,
                                  std::int32_t seq, std::int32_t floor) const {
  Message m = msg;
  m.ids[6] = kind | (bcast ? kBcastBit : 0) | (floor << kFloorShift);
  m.ids[7] = seq;
  return m;
}

std::int32_t ReliableLink::start(int from, const Message& msg, bool bcast,
                                 std::vector<int> waiting, Message& out) {
  std::int32_t& next = next_seq_[static_cast<std::size_t>(from)];
  RIPSNAV_ASSERT(next <= kMaxSeq, "ReliableLink sequence numbers exhausted");
  const std::int32_t seq = next++;
  out = with_header(msg, kData, bcast, seq, 0);
  if (!waiting.empty()) pending_.emplace(key(from, seq), Pending{out, std::move(waiting), 1});
  out.ids[6] |= floor_of(from, seq) << kFloorShift;
  return seq;
}

void ReliableLink::arm(std::uint64_t k) {
  // weak_ptr: a timer outliving the link does nothing.
  timers_.call_at(inner_.now() + def_.timeout_ms,
                  [alive = std::weak_ptr<ReliableLink*>(alive_), k] {
                    if (const auto self = alive.lock()) (*self)->on_timer(k);
                  });
}

void ReliableLink::send(int from, int to, const Message& msg) {
  check_reserved(msg);
  if (!def_.enabled) return inner_.send(from, to, msg);
  check_robot(from);
  check_robot(to);
  RIPSNAV_ASSERT(from != to, "send to self");
  Message out;
  const std::int32_t seq = start(from, msg, false, {to}, out);
  arm(key(from, seq));
  inner_.send(from, to, out);
}

void ReliableLink::broadcast(int from, const Message& msg) {
  check_reserved(msg);
  inner_.broadcast(from, msg);  // kind 0: plain
}

void ReliableLink::broadcast_to(int from, const Message& msg, std::span<const int> receivers) {
  check_reserved(msg);
  if (!def_.enabled) return inner_.multicast(from, msg, receivers);
  check_robot(from);
  std::vector<int> waiting(receivers.begin(), receivers.end());
  std::sort(waiting.begin(), waiting.end());
  waiting.erase(std::unique(waiting.begin(), waiting.end()), waiting.end());
  for (int r : waiting) {
    check_robot(r);
    RIPSNAV_ASSERT(r != from, "broadcast_to lists the sender");
  }
  const bool tracked = !waiting.empty();
  Message out;
  const std::int32_t seq = start(from, msg, true, std::move(waiting), out);
  if (tracked) arm(key(from, seq));
  inner_.broadcast(from, out);
}

void ReliableLink::on_timer(std::uint64_t k) {
  const auto it = pending_.find(k);
  if (it == pending_.end()) return;  // acked, given up or cancelled meanwhile
  const int from = static_cast<int>(k >> 32);
  if (it->second.attempts >= def_.max_attempts) {
    ++cnt(from).gave_up;
    pending_.erase(it);
    return;
  }
  ++it->second.attempts;
  // Copies: an inner transport that delivers synchronously could ack (and erase) inside send.
  const std::vector<int> waiting = it->second.waiting;
  Message out = it->second.msg;
  out.ids[6] |= floor_of(from, out.ids[7]) << kFloorShift;
  arm(k);
  for (int to : waiting) {
    ++cnt(from).resent;
    inner_.send(from, to, out);
  }
}

void ReliableLink::cancel_before(std::uint64_t epoch) {
  for (auto it = pending_.begin(); it != pending_.end();) {
    if (it->second.msg.epoch < epoch) {
      ++cnt(static_cast<int>(it->first >> 32)).cancelled;
      it = pending_.erase(it);
    } else {
      ++it;
    }
  }
}

void ReliableLink::on_inner(int robot, const Message& m) {
  const std::int32_t kind = m.ids[6] & kKindMask;
  const std::size_t r = static_cast<std::size_t>(robot);
  if (kind == kPlain) {
    if (handlers_[r]) handlers_[r](m);
    return;
  }
  if (m.sender < 0 || static_cast<std::size_t>(m.sender) >= handlers_.size()) return;
  const std::int32_t seq = m.ids[7];
  if (kind == kAck) {
    const auto it = pending_.find(key(robot, seq));
    if (it == pending_.end()) return;  // finished or unknown
    auto& w = it->second.waiting;
    const auto at = std::lower_bound(w.begin(), w.end(), m.sender);
    if (at == w.end() || *at != m.sender) return;  // an unlisted receiver, or a second ack
    w.erase(at);
    if (w.empty()) pending_.erase(it);
    return;
  }
  if (kind != kData) return;  // not ours

  // Always ack, also duplicates: the previous ack may have been lost.
  Message ack;
  ack.epoch = m.epoch;
  ack.stage = m.stage;
  ack.ids[6] = kAck;
  ack.ids[7] = seq;
  ++cnt(robot).acks_sent;
  inner_.send(robot, m.sender, ack);

  Window& w = windows_[key(robot, m.sender)];
  // Moves `contiguous` over the numbers received right above it.
  auto absorb = [&w] {
    auto run = w.above.begin();
    while (run != w.above.end() && *run <= w.contiguous + 1) {
      w.contiguous = std::max(w.contiguous, *run);
      ++run;
    }
    w.above.erase(w.above.begin(), run);
  };
  const std::int32_t floor = static_cast<std::int32_t>(static_cast<std::uint32_t>(m.ids[6]) >>
                                                       kFloorShift);
  if (floor - 1 > w.contiguous) {  // the sender finished everything below its floor
    w.contiguous = floor - 1;
    absorb();
  }
  const auto at = std::lower_bound(w.above.begin(), w.above.end(), seq);
  if (seq <= w.contiguous || (at != w.above.end() && *at == seq)) {
    ++cnt(robot).duplicates_dropped;
    return;
  }
  w.above.insert(at, seq);
  absorb();

  if (!handlers_[r]) return;
  Message up = m;
  up.ids[6] = 0;
  up.ids[7] = 0;
  if (m.ids[6] & kBcastBit) up.receiver = kBroadcast;  // re-sends travel as unicasts
  handlers_[r](up);
}

}  // namespace ripsnav
