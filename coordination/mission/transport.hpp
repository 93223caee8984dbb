// The transport layer of the decentralized runtime: how the agents of the thesis's Ch. 5 stages
// exchange messages with their communication neighbours. The runtime sees only this interface;
// SimNetwork (coordination/sim_network.hpp) is the seeded discrete-event implementation used by
// tests and experiments, and a later issue adds Cyclone DDS behind the same interface.
//
// Contract (what every transport provides and what the runtime must tolerate):
//  * Best-effort datagrams. A message may be lost, delivered twice, or overtaken by a later one;
//    there are no acknowledgments and no delivery reports. The runtime builds whatever
//    reliability it needs (confirmations, retries, epoch checks) on top.
//  * send(from, to, m) reaches `to` only if it is a neighbour (within R of `from` when the
//    message leaves); broadcast(from, m) reaches the robots within R of `from` at that moment
//    (the thesis's agents broadcast to their neighbours). Range is physical, not a parameter of
//    the interface: the simulator decides it from positions, a radio decides it by itself. In a
//    push the head can leave its child's range before the child's confirmation is sent, so the
//    runtime must be ready to relay confirmations over other neighbours.
//  * The transport stamps `sender` (= from) and `receiver` (= to, or kBroadcast); a robot cannot
//    forge either. `epoch` and `stage` are carried unchanged: discarding messages of old epochs
//    is the runtime's business.
//  * Delivery calls the handler registered with on_receive for the receiving robot. A robot
//    without a handler drops what it receives. Handlers may call send and broadcast; deliveries
//    to one robot are never concurrent with each other. Handlers must not call on_receive.
//  * now() is the transport's clock in milliseconds, monotone non-decreasing: simulated time in
//    SimNetwork (never wall time), a steady wall clock since the transport started in a DDS
//    transport. Timeouts of the runtime are expressed in this clock only.
//  * Messages have one fixed wire size (Message::kWireBytes), so traffic is counted in bytes the
//    same way in simulation and on a real network; encode/decode define the byte layout.
//
// Nothing simulated (positions, loss, latency, silent robots, running the event loop) belongs
// to this interface; those controls live on SimNetwork only.
//
// What a DDS transport (later issue) must provide: this interface unchanged; now() from a steady
// wall clock; the 113-byte layout below as its one sample type, best-effort and volatile (no
// retransmission, no history for late joiners), each robot keeping the samples addressed to it or
// to kBroadcast; broadcast range either physical (a radio) or emulated by dropping samples from
// senders farther than R (from the positions the robots publish); handlers called from its
// listener thread, serialized per robot. Loss, duplication and reordering then come from the
// network instead of a seed, and the runtime's tests on SimNetwork cover them.
#pragma once
#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <span>

namespace ripsnav {

// `receiver` of a broadcast message.
inline constexpr std::int32_t kBroadcast = -1;

// One datagram. Wire layout (little-endian, packed, no padding), 113 bytes:
//   offset 0   int32  sender
//   offset 4   int32  receiver (kBroadcast = -1 for a broadcast)
//   offset 8   uint64 epoch    (the step number)
//   offset 16  uint8  stage
//   offset 17  8 x float64 values (IEEE 754 binary64)
//   offset 81  8 x int32   ids
// sizeof(Message) is larger (alignment padding); counters use kWireBytes.
struct Message {
  static constexpr std::size_t kSlots = 8;
  static constexpr std::size_t kWireBytes = 4 + 4 + 8 + 1 + kSlots * 8 + kSlots * 4;

  std::int32_t sender = -1;
  std::int32_t receiver = kBroadcast;
  std::uint64_t epoch = 0;
  std::uint8_t stage = 0;
  std::array<double, kSlots> values{};     // e.g. distances, coordinates, keys
  std::array<std::int32_t, kSlots> ids{};  // e.g. robot ids, simplex vertices, hop counts

  friend bool operator==(const Message&, const Message&) = default;
};
static_assert(Message::kWireBytes == 113);

using WireBytes = std::array<std::byte, Message::kWireBytes>;
WireBytes encode(const Message& m);
// Every byte string of the wire size decodes (bit-exact inverse of encode).
Message decode(std::span<const std::byte, Message::kWireBytes> bytes);

class Transport {
 public:
  using Handler = std::function<void(const Message& msg)>;

  virtual ~Transport() = default;
  // Robots are 0 .. robots()-1.
  virtual int robots() const = 0;
  // To one neighbour `to` != from.
  virtual void send(int from, int to, const Message& msg) = 0;
  // To every robot within R of `from` (not `from` itself).
  virtual void broadcast(int from, const Message& msg) = 0;
  // To the listed robots among those within R of `from`: one transmission, as a broadcast whose
  // unlisted receivers drop it by its header. The default broadcasts (they then drop it above).
  virtual void multicast(int from, const Message& msg, std::span<const int> receivers) {
    (void)receivers;
    broadcast(from, msg);
  }
  // Replaces the robot's handler; an empty function unregisters it.
  virtual void on_receive(int robot, Handler handler) = 0;
  // Milliseconds.
  virtual double now() const = 0;
};

// Timers of the runtime (retransmissions, stage deadlines), in the transport's clock. A timer
// fires once, at or after t_ms, on the same thread as deliveries and never concurrently with
// them. SimNetwork fires timers inside its event loop in (time, sequence) order shared with the
// deliveries, so a run stays bit-reproducible; a DDS transport fires them from its poll loop.
class TimerService {
 public:
  virtual ~TimerService() = default;
  virtual void call_at(double t_ms, std::function<void()> fn) = 0;
};

}  // namespace ripsnav
