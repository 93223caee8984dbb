// DdsTransport: the Transport of transport.hpp over Eclipse Cyclone DDS 0.10 (C API), for robots
// that run in separate processes (or machines). One DDS participant per process; the process
// hosts any number of robots (DdsDef::local_robots). This header includes no DDS header: the
// Cyclone types stay inside dds_transport*.cpp (dds_transport_impl.hpp is private to them), so
// only ripsnav::dds depends on Cyclone.
//
// Topics (types in coordination/dds/ripsnav_msgs.idl, in the DDS partition DdsDef::partition):
//  * "rt/ripsnav/msg"          ripsnav::dds::Msg, the fields of Message one to one. Every process
//    receives every sample and keeps those addressed to its local robots or to kBroadcast (a
//    robot does not receive its own broadcast). QoS: reliable, keep-all, volatile. Samples
//    between two robots of one process do not go through DDS: poll() delivers them from an
//    in-process queue, with the same range rule (a broadcast is still written, for the others).
//  * "rt/ripsnav/robot_state"  ripsnav::dds::RobotState {id (key), epoch, x, y, z}, the latest
//    pose of each robot, written by publish_state. QoS: reliable, keep-last 1 per robot,
//    transient-local (a process that joins late still learns every robot's last pose).
//
// Differences from the contract's sketch in transport.hpp, on purpose:
//  * Reliable keep-all instead of best-effort: the runtime must still tolerate loss (the contract
//    does not change), but the transport adds none of its own, so a lost message in a DDS run
//    means a range decision, never a full queue.
//  * Poll-based, not a listener: handlers run inside poll(), on the caller's thread, in the order
//    the samples were taken. This is deterministic for one process and needs no locking in the
//    runtime; deliveries to one robot are trivially never concurrent. Use one thread per
//    DdsTransport (send, broadcast, publish_state, on_receive and poll are not thread-safe).
//
// Range emulation (broadcast and send alike): a sample from `s` is delivered to local robot `r`
// only if the receiving process knows both poses (the latest robot_state samples it has taken,
// and its own robots' poses as published) and within(pos(s), pos(r), R) holds (distance exactly
// R is in range, as in SimNetwork). Unknown pose: dropped (counted). R = infinity disables the
// filter. The decision is made at delivery with the poses known then, not at sending; states
// and messages travel on different topics, so a pose published just before a message may be
// taken after it (publish, then wait until peers see the pose, when it matters).
//
// Network safety: the constructor creates the DDS domain itself, before any participant exists,
// from a built-in configuration that keeps all traffic on 127.0.0.1 (unicast only, no multicast,
// SO_DONTROUTE, peers 127.0.0.1, participant index auto up to max_participants). Only an explicit
// DdsDef::config_file replaces it; an inherited CYCLONEDDS_URI is ignored with a one-line
// warning and removed from this process's environment. Within one process all DdsTransports of
// a domain share that domain (Cyclone creates it once per process) and must agree on its config.
#pragma once
#include <cstddef>
#include <cstdint>
#include <limits>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "coordination/mission/transport.hpp"
#include "geometry/types.hpp"

namespace ripsnav {

// A Cyclone DDS call failed: "what: <dds_strretcode text>".
struct DdsError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct DdsDef {
  int domain_id = 0;              // DDS domain, 0 .. 230
  std::vector<int> local_robots;  // robots hosted by this process, distinct, in 0 .. robots-1
  int robots = 0;                 // team size, >= 1
  int max_participants = 8;       // DDS processes on this host (1 .. 100): participant indices
  std::string config_file;        // empty: the built-in loopback config; else a Cyclone XML file
  double R = std::numeric_limits<double>::infinity();  // emulated radius, >= 0; inf: no filter
  std::string partition = "ripsnav";  // DDS partition of both topics; keeps teams apart
  // false: no protocol reader until open_reader() (a test seam: a process whose reader the
  // peers match late, as discovery may do under load).
  bool open_reader = true;
};

enum class WaitStatus : std::uint8_t { Ready, Timeout };

// Receiver side counts of one process (samples of robots of other processes are not counted).
struct DdsCounters {
  std::uint64_t sent = 0;              // send + broadcast calls
  std::uint64_t taken = 0;             // protocol samples taken from DDS
  std::uint64_t delivered = 0;         // copies handed to a local robot (its handler, if any)
  std::uint64_t out_of_range = 0;      // copies dropped: sender farther than R
  std::uint64_t unknown_position = 0;  // copies dropped: sender's or receiver's pose unknown
  std::uint64_t malformed = 0;         // samples with sender/receiver ids outside the team
  std::uint64_t states = 0;            // robot_state samples taken
  std::uint64_t looped = 0;            // samples delivered in process (a local receiver), not by DDS
};

class DdsTransport final : public Transport {
 public:
  // Asserts a valid def. Throws InputError(config_file, ...) for an unreadable or rejected
  // config file (with Cyclone's reason in the one line), InputError(config_file or "built-in
  // DDS config", "DDS domain D: participant index I is already in use ...") when the unicast
  // ports of a fixed ParticipantIndex are bound by another socket of this host (or "no free
  // participant index" when auto finds none up to its maximum), and DdsError when Cyclone
  // cannot create an entity.
  explicit DdsTransport(const DdsDef& def);
  ~DdsTransport() override;
  DdsTransport(const DdsTransport&) = delete;
  DdsTransport& operator=(const DdsTransport&) = delete;

  int robots() const override;
  // `from` must be a local robot (a process cannot speak for robots it does not host).
  void send(int from, int to, const Message& msg) override;
  void broadcast(int from, const Message& msg) override;
  void on_receive(int robot, Handler handler) override;
  // Steady wall clock, milliseconds since construction.
  double now() const override;

  // Publishes the pose of local `robot` (also known locally at once).
  void publish_state(int robot, const Vec3& pos, std::uint64_t epoch = 0);
  // Latest pose known for `robot`, if any.
  std::optional<Vec3> state(int robot) const;
  // The epoch that pose was published with (same availability as state()).
  std::optional<std::uint64_t> state_epoch(int robot) const;

  // Waits up to timeout_ms for samples, then takes the robot states and up to max_samples
  // protocol samples available and dispatches them to the handlers (on this thread). Returns the
  // copies delivered. timeout_ms = 0 never blocks. Samples that handlers send to local robots
  // are taken in the same call while max_samples allows.
  std::size_t poll(double timeout_ms, std::size_t max_samples = 4096);
  // Waits until `transports` DdsTransports of this team (this one included) have matched both
  // topics in both directions, as this side sees it (a peer may not have matched our reader
  // yet: see reaches); samples written before a match are not delivered to that reader. A
  // reader not opened yet (DdsDef::open_reader) is not waited for.
  // At the timeout, if endpoints in this partition use one of our topic names with another type
  // name (a program built from another IDL: they never match), throws InputError("DDS domain D",
  // "no peer with the ripsnav message types matched within T ms ...: topic T has type 'X'
  // instead of 'Y' (n writer(s), m reader(s)) ...") instead of returning Timeout.
  WaitStatus wait_for_transports(int transports, double timeout_ms);
  // Whether a protocol sample sent to `robot` now reaches its process: a sample of `robot` has
  // been taken here (which names its DDS participant) and our writer has matched that
  // participant's reader. Discovery matches each endpoint on each side separately, so hearing
  // from a process does not mean reaching it, and a volatile sample written before the match
  // is lost. Local robots: always.
  bool reaches(int robot) const;
  // Creates the protocol reader when DdsDef::open_reader was false (else a no-op).
  void open_reader();
  // Waits until every reader matched so far acknowledged everything written (before exiting).
  WaitStatus flush(double timeout_ms);

  const DdsCounters& counters() const;
  const DdsDef& def() const;
  // The XML given to dds_create_domain (the built-in config, or the file's text).
  const std::string& domain_config() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// The built-in loopback-only Cyclone configuration for max_participants processes.
std::string dds_loopback_config(int max_participants);

}  // namespace ripsnav
