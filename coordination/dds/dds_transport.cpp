#include "coordination/dds/dds_transport.hpp"

#include <algorithm>
#include <chrono>
#include <utility>

#include "coordination/dds/dds_transport_impl.hpp"

// The parts of DdsTransport::Impl (dds_transport_impl.hpp): the shared domain and its config in
// dds_transport_domain.cpp; participant, QoS, topics, readers and writers in
// dds_transport_participant.cpp; sample conversion, writing, taking and delivery in
// dds_transport_samples.cpp; matching, reachability and flushing in dds_transport_discovery.cpp.

namespace ripsnav {

using dds_detail::check;

DdsTransport::DdsTransport(const DdsDef& def) : impl_(std::make_unique<Impl>()) {
  impl_->init_team(def);
  impl_->open_domain();
  impl_->create_entities();
  if (def.open_reader) impl_->make_msg_reader();
}

void DdsTransport::open_reader() {
  if (impl_->msg_reader == 0) impl_->make_msg_reader();
}

DdsTransport::~DdsTransport() = default;

int DdsTransport::robots() const { return impl_->def.robots; }

void DdsTransport::send(int from, int to, const Message& msg) {
  impl_->check_robot(to);
  RIPSNAV_ASSERT(to != from, "send to oneself");
  impl_->write(from, to, msg);
}

void DdsTransport::broadcast(int from, const Message& msg) { impl_->write(from, kBroadcast, msg); }

void DdsTransport::on_receive(int robot, Handler handler) {
  impl_->check_robot(robot);
  impl_->handlers[static_cast<std::size_t>(robot)] = std::move(handler);
}

double DdsTransport::now() const {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - impl_->t0)
      .count();
}

void DdsTransport::publish_state(int robot, const Vec3& p, std::uint64_t epoch) {
  impl_->check_local(robot);
  const ripsnav_dds_RobotState s{robot, epoch, p[0], p[1], p[2]};
  check(dds_write(impl_->state_writer, &s), "dds_write(robot_state)");
  impl_->pos[static_cast<std::size_t>(robot)] = p;
  impl_->pos_epoch[static_cast<std::size_t>(robot)] = epoch;
}

std::optional<Vec3> DdsTransport::state(int robot) const {
  impl_->check_robot(robot);
  return impl_->pos[static_cast<std::size_t>(robot)];
}

std::size_t DdsTransport::poll(double timeout_ms, std::size_t max_samples) {
  Impl& I = *impl_;
  if (timeout_ms > 0 && I.loopback_head == I.loopback.size()) {
    const auto ns = static_cast<dds_duration_t>(std::min(timeout_ms, 1e9) * 1e6);
    check(dds_waitset_wait(I.waitset, nullptr, 0, ns), "dds_waitset_wait");
  }
  // States first: a pose published before a message should decide that message's range.
  I.take_states();
  std::size_t delivered = 0;
  std::size_t used = I.take_loopback(max_samples, delivered);
  used += I.take_messages(max_samples - used, delivered);
  // Replies that the DDS samples' handlers sent to local robots.
  I.take_loopback(max_samples - used, delivered);
  return delivered;
}

std::optional<std::uint64_t> DdsTransport::state_epoch(int robot) const {
  impl_->check_robot(robot);
  if (!impl_->pos[static_cast<std::size_t>(robot)]) return std::nullopt;
  return impl_->pos_epoch[static_cast<std::size_t>(robot)];
}

const DdsCounters& DdsTransport::counters() const { return impl_->counters; }
const DdsDef& DdsTransport::def() const { return impl_->def; }
const std::string& DdsTransport::domain_config() const { return impl_->config; }

}  // namespace ripsnav
