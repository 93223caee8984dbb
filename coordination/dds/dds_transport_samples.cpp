#include <algorithm>
#include <array>
#include <cmath>
#include <iterator>

#include "coordination/dds/dds_transport_impl.hpp"
#include "geometry/predicates.hpp"

namespace ripsnav {

using namespace dds_detail;

ripsnav_dds_Msg dds_detail::to_sample(int from, std::int32_t to, const Message& m) {
  ripsnav_dds_Msg s{};
  // The transport stamps sender and receiver (transport.hpp): the caller's fields are ignored.
  s.sender = from;
  s.receiver = to;
  s.epoch = m.epoch;
  s.stage = m.stage;
  std::copy(m.values.begin(), m.values.end(), s.values);
  std::copy(m.ids.begin(), m.ids.end(), s.ids);
  return s;
}

Message dds_detail::to_message(const ripsnav_dds_Msg& s) {
  Message m;
  m.sender = s.sender;
  m.receiver = s.receiver;
  m.epoch = s.epoch;
  m.stage = s.stage;
  std::copy(std::begin(s.values), std::end(s.values), m.values.begin());
  std::copy(std::begin(s.ids), std::end(s.ids), m.ids.begin());
  return m;
}

void DdsTransport::Impl::write(int from, std::int32_t to, const Message& m) {
  check_local(from);
  const ripsnav_dds_Msg s = to_sample(from, to, m);
  ++counters.sent;
  const bool to_local = to != kBroadcast && to >= 0 && to < def.robots && local[static_cast<std::size_t>(to)] != 0;
  if (to_local || (to == kBroadcast && local_count > 1)) {
    loopback.push_back(s);
    ++counters.looped;
  }
  if (!to_local) check(dds_write(msg_writer, &s), "dds_write(msg)");
}

std::size_t DdsTransport::Impl::take_loopback(std::size_t max_samples, std::size_t& delivered) {
  std::size_t total = 0;
  // Handlers may send: what they queue is delivered in this call too, up to max_samples.
  while (loopback_head < loopback.size() && total < max_samples) {
    const ripsnav_dds_Msg s = loopback[loopback_head++];
    ++total;
    if (s.receiver != kBroadcast) {
      deliver_to(s.receiver, s, delivered);
      continue;
    }
    for (int r : def.local_robots)
      if (r != s.sender) deliver_to(r, s, delivered);
  }
  if (loopback_head == loopback.size()) {
    loopback.clear();
    loopback_head = 0;
  }
  return total;
}

std::size_t DdsTransport::Impl::take_states() {
  std::array<ripsnav_dds_RobotState, kTakeBatch> buf{};
  std::array<void*, kTakeBatch> ptr{};
  std::array<dds_sample_info_t, kTakeBatch> info{};
  for (std::size_t i = 0; i < kTakeBatch; ++i) ptr[i] = &buf[i];
  std::size_t total = 0;
  for (;;) {
    const dds_return_t n =
        check(dds_take(state_reader, ptr.data(), info.data(), kTakeBatch, kTakeBatch),
              "dds_take(robot_state)");
    for (dds_return_t i = 0; i < n; ++i) {
      if (!info[static_cast<std::size_t>(i)].valid_data) continue;  // disposal / liveliness
      const auto& s = buf[static_cast<std::size_t>(i)];
      ++counters.states;
      if (s.id < 0 || s.id >= def.robots) {
        ++counters.malformed;
        continue;
      }
      // Our own robots' poses are set by publish_state; their samples coming back may be older.
      if (local[static_cast<std::size_t>(s.id)] != 0) continue;
      pos[static_cast<std::size_t>(s.id)] = Vec3(s.x, s.y, s.z);
      pos_epoch[static_cast<std::size_t>(s.id)] = s.epoch;
    }
    total += static_cast<std::size_t>(n);
    if (static_cast<std::size_t>(n) < kTakeBatch) return total;
  }
}

void DdsTransport::Impl::deliver_to(int robot, const ripsnav_dds_Msg& s, std::size_t& delivered) {
  if (std::isfinite(def.R)) {
    const auto& ps = pos[static_cast<std::size_t>(s.sender)];
    const auto& pr = pos[static_cast<std::size_t>(robot)];
    if (!ps || !pr) {
      ++counters.unknown_position;
      return;
    }
    if (!within<3>(*ps, *pr, def.R)) {
      ++counters.out_of_range;
      return;
    }
  }
  ++counters.delivered;
  ++delivered;
  const Message m = to_message(s);
  // Handlers must not call on_receive (transport.hpp), so the reference stays valid.
  const Handler& h = handlers[static_cast<std::size_t>(robot)];
  if (h) h(m);
}

void DdsTransport::Impl::deliver(const ripsnav_dds_Msg& s, std::size_t& delivered) {
  const bool bcast = s.receiver == kBroadcast;
  if (s.sender < 0 || s.sender >= def.robots ||
      (!bcast && (s.receiver < 0 || s.receiver >= def.robots))) {
    ++counters.malformed;
    return;
  }
  if (!bcast) {
    if (local[static_cast<std::size_t>(s.receiver)] != 0) deliver_to(s.receiver, s, delivered);
    return;
  }
  // Our own broadcast: its local copies went through the loopback.
  if (local[static_cast<std::size_t>(s.sender)] != 0) return;
  for (int r : def.local_robots)
    if (r != s.sender) deliver_to(r, s, delivered);
}

void DdsTransport::Impl::note_sender(int sender, dds_instance_handle_t writer) {
  if (sender < 0 || sender >= def.robots) return;  // malformed: counted by deliver
  const auto s = static_cast<std::size_t>(sender);
  if (sender_writer[s] == writer && sender_participant[s]) return;
  sender_writer[s] = writer;
  // The writer is matched (we just took its sample); null only if it vanished since.
  dds_builtintopic_endpoint_t* e = dds_get_matched_publication_data(msg_reader, writer);
  if (e == nullptr) return;
  sender_participant[s] = e->participant_key;
  dds_builtintopic_free_endpoint(e);
}

std::size_t DdsTransport::Impl::take_messages(std::size_t max_samples, std::size_t& delivered) {
  if (msg_reader == 0) return 0;
  std::array<ripsnav_dds_Msg, kTakeBatch> buf{};
  std::array<void*, kTakeBatch> ptr{};
  std::array<dds_sample_info_t, kTakeBatch> info{};
  for (std::size_t i = 0; i < kTakeBatch; ++i) ptr[i] = &buf[i];
  std::size_t total = 0;
  while (total < max_samples) {
    const std::size_t want = std::min(kTakeBatch, max_samples - total);
    const dds_return_t n =
        check(dds_take(msg_reader, ptr.data(), info.data(), want, static_cast<uint32_t>(want)),
              "dds_take(msg)");
    // Handlers may send; their samples to local robots go to the loopback (poll delivers them).
    for (dds_return_t i = 0; i < n; ++i) {
      if (!info[static_cast<std::size_t>(i)].valid_data) continue;
      ++counters.taken;
      note_sender(buf[static_cast<std::size_t>(i)].sender,
                  info[static_cast<std::size_t>(i)].publication_handle);
      deliver(buf[static_cast<std::size_t>(i)], delivered);
    }
    total += static_cast<std::size_t>(n);
    if (n == 0) break;  // not n < want: more may have arrived meanwhile
  }
  return total;
}

}  // namespace ripsnav
