// SimNetwork: the seeded discrete-event Transport of tests and experiments. Its clock is
// simulated milliseconds, never wall time; the same seed gives the same deliveries, in the same
// order, at the same times, bit for bit.
//
// Rules:
//  * Range is decided when a message is sent: a copy is scheduled for a receiver only if both
//    robots are within R (exact `within`, distance exactly R is in range) at that moment and
//    neither is silent. Positions change only through set_positions; a message in flight is
//    delivered even if the robots have moved apart since (in a push the head may leave its
//    child's range, so the child's confirmation may need a relay: see transport.hpp).
//  * send to a robot out of range or silent counts as `unreachable` and draws no random number.
//  * Every (message, receiver) link draws, in this order, from one SplitMix64 stream: the loss
//    draw, the duplication draw and two latencies. All four are drawn even when unused, so with
//    one seed a different loss or dup probability changes which copies exist, not the latencies
//    of the others. A lost link is dropped; a duplicated one is delivered twice, each copy with
//    its own latency. Independent latencies make messages reorder naturally.
//  * Deliveries happen only inside run_until_idle / step_until, in the total order (time,
//    sequence number); sequence numbers are assigned as copies are scheduled, so ties (e.g.
//    constant latency) keep send order. Handlers may send; their messages leave at the current
//    simulated time.
//  * A silent robot neither sends (its calls are ignored and not counted) nor receives: copies
//    in flight to a robot that became silent are dropped at delivery (`dropped`). Its own
//    messages already in flight still arrive.
//
// Counters (per robot and stage, per epoch, total) follow the sender for what happens to a
// transmission and the receiver for deliveries; see TrafficCounts. When the network is idle
// (nothing in flight), for every aggregate:
//   links == lost + delivered + dropped - duplicated,  bytes_sent == sent * kWireBytes,
//   bytes_delivered == delivered * kWireBytes.
// reset_counters() is meant for an idle network; copies still in flight count in the new
// counters when they arrive.
#pragma once
#include <cstdint>
#include <limits>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "geometry/point_grid.hpp"
#include "coordination/decentralized/event_queue.hpp"
#include "coordination/mission/transport.hpp"
#include "geometry/rng.hpp"
#include "geometry/types.hpp"

namespace ripsnav {

enum class LatencyKind : std::uint8_t { Const, Uniform, Exp };

// Latency distribution in simulated milliseconds. Text forms: `const:MS`, `uniform:LO:HI`
// (0 <= LO <= HI, draws in [LO, HI]), `exp:MEAN` (MEAN > 0, exponential with that mean).
struct Latency {
  LatencyKind kind = LatencyKind::Uniform;
  double a = 0.1;  // Const: the latency; Uniform: LO; Exp: MEAN
  double b = 1.0;  // Uniform: HI; unused otherwise

  friend bool operator==(const Latency&, const Latency&) = default;
};

// Parses the text forms above; InputError(source, ...) naming the expected form on bad text.
Latency parse_latency(std::string_view text, const std::string& source = "latency");
// Text form that parses back to the same value (shortest round-trip doubles).
std::string to_string(const Latency& l);

struct SimNetworkDef {
  Latency latency;         // uniform:0.1:1.0 ms
  double loss = 0.0;       // probability that a link's copy is dropped, in [0, 1]
  double dup = 0.0;        // probability that a delivered link arrives twice, in [0, 1]
  double R = 10.0;         // communication radius, >= 0
  std::uint64_t seed = 1;  // the only source of randomness
};

// Message counts of one robot and stage (or any sum of them).
struct TrafficCounts {
  // Sender side.
  std::uint64_t sent = 0;         // transmissions: send and broadcast calls of a non-silent robot
  std::uint64_t links = 0;        // (transmission, reachable receiver) pairs scheduled or lost
  std::uint64_t unreachable = 0;  // sends whose receiver was out of range or silent
  std::uint64_t lost = 0;         // links dropped by the loss draw
  std::uint64_t duplicated = 0;   // links delivered twice (counts the extra copy)
  std::uint64_t bytes_sent = 0;   // sent * kWireBytes (a broadcast is one transmission)
  // Receiver side.
  std::uint64_t delivered = 0;  // copies handed to the receiver (a handler, if registered)
  std::uint64_t dropped = 0;    // copies that arrived while the receiver was silent
  std::uint64_t bytes_delivered = 0;

  TrafficCounts& operator+=(const TrafficCounts& o);
  friend bool operator==(const TrafficCounts&, const TrafficCounts&) = default;
};

struct EpochCounts {
  std::uint64_t epoch = 0;
  TrafficCounts counts;  // all robots and stages
};

struct NetworkCounters {
  int robots = 0;
  // [stage][robot] for stages 0 .. the highest used since the last reset (stages are small
  // numbers: the table grows to (highest + 1) x robots).
  std::vector<std::vector<TrafficCounts>> by_stage;
  std::vector<EpochCounts> by_epoch;  // ascending epoch, only epochs that carried traffic
  TrafficCounts total;
  // Simulated time of the first transmission since the reset (-1 when none) and the time at
  // which the network last became idle (the last delivery, or a send that scheduled nothing
  // while nothing was in flight). last_idle_ms - first_send_ms is the time a stage or step took
  // to converge when it started from an idle network.
  double first_send_ms = -1.0;
  double last_idle_ms = 0.0;

  TrafficCounts at(int robot, int stage) const;    // zero for stages not used
  TrafficCounts robot(int robot) const;            // summed over stages
  TrafficCounts stage(int stage) const;            // summed over robots
  TrafficCounts epoch(std::uint64_t epoch) const;  // zero for epochs without traffic
};

enum class RunStatus : std::uint8_t { Idle, EventLimit };

class SimNetwork final : public Transport, public TimerService {
 public:
  static constexpr std::uint64_t kNoLimit = std::numeric_limits<std::uint64_t>::max();

  // Asserts a valid def (probabilities in [0, 1], R >= 0, latency as parse_latency accepts).
  SimNetwork(int robots, const SimNetworkDef& def = {});

  int robots() const override { return static_cast<int>(pos_.size()); }
  void send(int from, int to, const Message& msg) override;
  void broadcast(int from, const Message& msg) override;
  // Links only to the listed receivers in range (ascending as given); one transmission.
  void multicast(int from, const Message& msg, std::span<const int> receivers) override;
  void on_receive(int robot, Handler handler) override;
  double now() const override { return now_; }
  // A timer at max(t, now()); it shares the (time, sequence) order with deliveries and keeps the
  // event loop busy (not idle) until it fires. Timers draw no random numbers.
  void call_at(double t_ms, std::function<void()> fn) override;

  // One position per robot; required before the first send. 2D positions are stored with z = 0
  // (the exact range decision is the same).
  void set_positions(std::span<const Vec2> pos);
  void set_positions(std::span<const Vec3> pos);
  void set_silent(int robot, bool silent);
  bool silent(int robot) const { return silent_[static_cast<std::size_t>(robot)] != 0; }

  // Delivers in (time, sequence) order until nothing is in flight, or until max_events
  // deliveries (handlers that keep answering each other never go idle). The clock ends at the
  // last delivery's time.
  RunStatus run_until_idle(std::uint64_t max_events = kNoLimit);
  // Delivers every copy due at time <= t, then sets the clock to t (t >= now()).
  void step_until(double t);
  // Idle: no message in flight and no pending timer.
  bool idle() const { return heap_.empty() && timers_.empty(); }
  std::size_t in_flight() const { return heap_.size(); }
  std::size_t pending_timers() const { return timers_.size(); }

  const NetworkCounters& counters() const { return counters_; }
  void reset_counters();
  const SimNetworkDef& def() const { return def_; }

 private:
  struct Event {
    double time;
    std::uint64_t seq;
    std::uint32_t slot;  // message in pool_
    std::int32_t to;
  };
  using Field = std::uint64_t TrafficCounts::*;

  void check_robot(int robot) const;
  std::uint32_t acquire(const Message& msg);
  void release(std::uint32_t slot);
  // Loss, dup and latency draws of one link; schedules 0, 1 or 2 copies. Returns the copies.
  int schedule_link(std::uint32_t slot, int from, int to, const Message& msg);
  double draw_latency(double u) const;
  void deliver_next();
  void fire_next_timer();
  bool timer_first();  // the next event is a timer
  TrafficCounts& cell(int robot, std::uint8_t stage);
  TrafficCounts& epoch_cell(std::uint64_t epoch);
  void count(int robot, const Message& msg, Field f, std::uint64_t n = 1);
  void count2(int robot, const Message& msg, Field f, Field g, std::uint64_t ng);  // f += 1, g += ng
  void sent_one(int from, const Message& msg);
  void build_links();
  std::optional<Message> transmission(int from, const Message& msg);
  std::span<const int> neighbours(int robot);  // in range and not silent, ascending

  SimNetworkDef def_;
  Rng rng_;
  double now_ = 0.0;
  std::uint64_t seq_ = 0;
  bool has_positions_ = false;
  bool delivering_ = false;

  std::vector<Vec3> pos_;
  std::vector<std::uint8_t> silent_;
  std::vector<Handler> handlers_;
  PointGrid<3> grid_;  // cells of size R for broadcasts in large teams
  bool grid_dirty_ = true;                // positions or silence changed: rebuild the links
  std::vector<std::size_t> link_start_;   // CSR of the links per robot
  std::vector<int> link_ids_;

  struct Timer {
    double time;
    std::uint64_t seq;
    std::uint32_t slot;  // in timer_fns_
  };
  std::vector<Timer> timers_;  // min-heap on (time, seq); seq shared with heap_
  std::vector<std::function<void()>> timer_fns_;
  std::vector<std::uint32_t> timer_free_;
  MonotoneQueue<Event> heap_;        // messages in flight, in (time, seq) order
  std::vector<Message> pool_;        // messages in flight; one slot per transmission
  std::vector<std::uint32_t> refs_;  // copies in flight per slot
  std::vector<std::uint32_t> free_;

  NetworkCounters counters_;
  std::size_t epoch_hint_ = 0;  // index of the last epoch counted
};

}  // namespace ripsnav
