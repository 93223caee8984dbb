// Private to coordination/dds/dds_transport*.cpp: DdsTransport's state (Impl) and the RAII
// helpers over the Cyclone C API its parts share. Includes Cyclone and the generated types.
#pragma once
#include <dds/dds.h>

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "coordination/dds/dds_transport.hpp"
#include "geometry/assert.hpp"
#include "ripsnav_msgs.h"

namespace ripsnav {
namespace dds_detail {

inline constexpr const char* kMsgTopic = "rt/ripsnav/msg";
inline constexpr const char* kStateTopic = "rt/ripsnav/robot_state";
// How long dds_write may block when the writer's history is full of unacknowledged samples
// (keep-all flow control) before send reports an error instead of hanging forever.
inline constexpr dds_duration_t kMaxBlocking = DDS_SECS(10);
inline constexpr std::size_t kTakeBatch = 64;

// ---- RAII over the C API -------------------------------------------------------------------

// Negative return codes become DdsError("what: <dds_strretcode>").
inline dds_return_t check(dds_return_t rc, const char* what) {
  if (rc < 0) throw DdsError(std::string(what) + ": " + dds_strretcode(rc));
  return rc;
}

// Owns one entity; dds_delete also deletes its children (a participant's topics, readers, ...).
class Entity {
 public:
  Entity() = default;
  Entity(dds_entity_t h, const char* what) : h_(check(h, what)) {}
  ~Entity() { reset(); }
  Entity(Entity&& o) noexcept : h_(std::exchange(o.h_, 0)) {}
  Entity& operator=(Entity&& o) noexcept {
    if (this != &o) {
      reset();
      h_ = std::exchange(o.h_, 0);
    }
    return *this;
  }
  dds_entity_t get() const { return h_; }
  void reset() {
    if (h_ > 0) dds_delete(h_);
    h_ = 0;
  }

 private:
  dds_entity_t h_ = 0;
};

class Qos {
 public:
  Qos() : q_(dds_create_qos()) { RIPSNAV_ASSERT(q_ != nullptr, "dds_create_qos failed"); }
  ~Qos() { dds_delete_qos(q_); }
  Qos(const Qos&) = delete;
  Qos& operator=(const Qos&) = delete;
  dds_qos_t* get() const { return q_; }

 private:
  dds_qos_t* q_;
};

// Protocol topic QoS (dds_transport_participant.cpp).
void msg_qos(Qos& q);

// ---- One domain per process and domain id (dds_transport_domain.cpp) ------------------------

// Cyclone creates a domain once per process (a second dds_create_domain fails), so the
// transports of one process share it; the last one deletes it.
struct Domain {
  Entity handle;
  std::string config;
  ~Domain();
};

std::string read_config_file(const std::string& path);
// `source` names the config in errors: the file, or empty for the built-in one.
std::shared_ptr<Domain> acquire_domain(int domain_id, const std::string& config,
                                       const std::string& source, int max_participants);

// ---- Samples (dds_transport_samples.cpp) ------------------------------------------------------

// The sample of `m` from `from` to `to` (the transport stamps sender and receiver).
ripsnav_dds_Msg to_sample(int from, std::int32_t to, const Message& m);
Message to_message(const ripsnav_dds_Msg& s);

}  // namespace dds_detail

struct DdsTransport::Impl {
  using Entity = dds_detail::Entity;
  using Domain = dds_detail::Domain;

  DdsDef def;
  std::string config;
  std::shared_ptr<Domain> domain;
  // Declared after `domain`, so deleted before it. Deleting the participant deletes the
  // publisher, subscriber, topics, readers, writers, read conditions and the waitset.
  Entity participant;
  dds_entity_t msg_writer = 0, msg_reader = 0, state_writer = 0, state_reader = 0;
  dds_entity_t subscriber = 0, msg_topic = 0;  // for a deferred msg_reader
  dds_entity_t waitset = 0;
  // Readers of the built-in DCPSPublication / DCPSSubscription topics, created at the first
  // readiness timeout (they are filled from what discovery knows already).
  dds_entity_t pub_info = 0, sub_info = 0;
  std::vector<char> local;  // [robot] hosted here
  int local_count = 0;
  // Samples between robots of this process, delivered by poll() without DDS: a unicast to a
  // local robot is never written, a broadcast is written for the other processes and queued
  // here for the local ones (its own copy that comes back from DDS is then skipped).
  std::vector<ripsnav_dds_Msg> loopback;
  std::size_t loopback_head = 0;
  std::vector<Handler> handlers;
  std::vector<std::optional<Vec3>> pos;
  std::vector<std::uint64_t> pos_epoch;  // [robot] epoch of pos (meaningful when pos is set)
  // [robot] the writer its last sample came from, and that writer's participant (reaches()).
  std::vector<dds_instance_handle_t> sender_writer;
  std::vector<std::optional<dds_guid_t>> sender_participant;
  std::chrono::steady_clock::time_point t0 = std::chrono::steady_clock::now();
  DdsCounters counters;

  void check_robot(int robot) const {
    RIPSNAV_ASSERT(robot >= 0 && robot < def.robots, "robot id outside the team");
  }
  void check_local(int robot) const {
    check_robot(robot);
    RIPSNAV_ASSERT(local[static_cast<std::size_t>(robot)] != 0,
                   "robot is not hosted by this DdsTransport");
  }
  // dds_transport_participant.cpp: the entities, in the order the constructor makes them.
  void init_team(const DdsDef& d);
  void open_domain();
  void create_entities();
  void make_msg_reader();
  // dds_transport_samples.cpp: writing and taking samples, delivery to local robots.
  void write(int from, std::int32_t to, const Message& m);
  void note_sender(int sender, dds_instance_handle_t writer);
  std::size_t take_states();
  std::size_t take_messages(std::size_t max_samples, std::size_t& delivered);
  void deliver(const ripsnav_dds_Msg& s, std::size_t& delivered);
  void deliver_to(int robot, const ripsnav_dds_Msg& s, std::size_t& delivered);
  // Delivers queued loopback samples (and those their handlers queue) up to max_samples.
  std::size_t take_loopback(std::size_t max_samples, std::size_t& delivered);
  // dds_transport_discovery.cpp
  std::vector<std::string> foreign_types();
};

}  // namespace ripsnav
