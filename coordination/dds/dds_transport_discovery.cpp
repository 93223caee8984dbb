#include <algorithm>
#include <array>
#include <chrono>
#include <cstring>
#include <map>
#include <thread>

#include "coordination/dds/dds_transport_impl.hpp"
#include "maps/input_error.hpp"

namespace ripsnav {

using namespace dds_detail;

WaitStatus DdsTransport::wait_for_transports(int transports, double timeout_ms) {
  Impl& I = *impl_;
  const auto deadline =
      std::chrono::steady_clock::now() + std::chrono::duration<double, std::milli>(timeout_ms);
  for (;;) {
    dds_publication_matched_status_t pm{}, ps{};
    dds_subscription_matched_status_t sm{}, ss{};
    check(dds_get_publication_matched_status(I.msg_writer, &pm),
          "dds_get_publication_matched_status");
    check(dds_get_publication_matched_status(I.state_writer, &ps),
          "dds_get_publication_matched_status");
    if (I.msg_reader != 0)
      check(dds_get_subscription_matched_status(I.msg_reader, &sm),
            "dds_get_subscription_matched_status");
    else
      sm.current_count = static_cast<std::uint32_t>(std::max(transports, 0));
    check(dds_get_subscription_matched_status(I.state_reader, &ss),
          "dds_get_subscription_matched_status");
    const auto need = static_cast<std::uint32_t>(std::max(transports, 0));
    if (pm.current_count >= need && ps.current_count >= need && sm.current_count >= need &&
        ss.current_count >= need)
      return WaitStatus::Ready;
    if (std::chrono::steady_clock::now() >= deadline) {
      // Endpoints on our topics in our partition with another type never match: say so.
      const std::vector<std::string> foreign = I.foreign_types();
      if (foreign.empty()) return WaitStatus::Timeout;
      const std::uint32_t matched =
          std::min({pm.current_count, ps.current_count, sm.current_count, ss.current_count});
      std::string what;
      for (const std::string& f : foreign) what += (what.empty() ? "" : "; ") + f;
      throw InputError("DDS domain " + std::to_string(I.def.domain_id),
                       "no peer with the ripsnav message types matched within " +
                           std::to_string(static_cast<long long>(timeout_ms)) + " ms (" +
                           std::to_string(matched) + " of " + std::to_string(need) +
                           " transports, this one included, in partition '" + I.def.partition +
                           "'): " + what + " (a program built from another IDL?)");
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
}

bool DdsTransport::reaches(int robot) const {
  const Impl& I = *impl_;
  I.check_robot(robot);
  if (I.local[static_cast<std::size_t>(robot)] != 0) return true;
  const auto& who = I.sender_participant[static_cast<std::size_t>(robot)];
  if (!who) return false;
  // By identity, not by count: a count says nothing about whose reader matched.
  std::vector<dds_instance_handle_t> rd(16);
  for (;;) {
    const dds_return_t n = check(dds_get_matched_subscriptions(I.msg_writer, rd.data(), rd.size()),
                                 "dds_get_matched_subscriptions");
    if (static_cast<std::size_t>(n) <= rd.size()) {
      rd.resize(static_cast<std::size_t>(n));
      break;
    }
    rd.resize(static_cast<std::size_t>(n));
  }
  for (const dds_instance_handle_t h : rd) {
    dds_builtintopic_endpoint_t* e = dds_get_matched_subscription_data(I.msg_writer, h);
    if (e == nullptr) continue;  // unmatched meanwhile
    const bool same = std::memcmp(e->participant_key.v, who->v, sizeof who->v) == 0;
    dds_builtintopic_free_endpoint(e);
    if (same) return true;
  }
  return false;
}

std::vector<std::string> DdsTransport::Impl::foreign_types() {
  const dds_entity_t p = participant.get();
  if (pub_info == 0)
    pub_info = check(dds_create_reader(p, DDS_BUILTIN_TOPIC_DCPSPUBLICATION, nullptr, nullptr),
                     "dds_create_reader(DCPSPublication)");
  if (sub_info == 0)
    sub_info = check(dds_create_reader(p, DDS_BUILTIN_TOPIC_DCPSSUBSCRIPTION, nullptr, nullptr),
                     "dds_create_reader(DCPSSubscription)");
  const std::pair<const char*, const char*> ours[] = {
      {kMsgTopic, ripsnav_dds_Msg_desc.m_typename},
      {kStateTopic, ripsnav_dds_RobotState_desc.m_typename}};
  // "topic T: type 'X' instead of 'Y' (n writers, m readers)", one entry per topic and type.
  std::map<std::pair<std::string, std::string>, std::pair<int, int>> seen;
  for (const dds_entity_t r : {pub_info, sub_info}) {
    constexpr std::size_t kMax = 256;
    std::array<void*, kMax> samples{};  // null: loaned samples
    std::array<dds_sample_info_t, kMax> info{};
    const dds_return_t n =
        check(dds_read(r, samples.data(), info.data(), kMax, kMax), "dds_read(built-in endpoints)");
    for (dds_return_t i = 0; i < n; ++i) {
      if (!info[static_cast<std::size_t>(i)].valid_data) continue;
      const auto* e =
          static_cast<const dds_builtintopic_endpoint_t*>(samples[static_cast<std::size_t>(i)]);
      if (e->topic_name == nullptr || e->type_name == nullptr) continue;
      const char* want = nullptr;
      for (const auto& [topic, type] : ours)
        if (std::strcmp(e->topic_name, topic) == 0) want = type;
      if (want == nullptr || std::strcmp(e->type_name, want) == 0) continue;
      // Only endpoints that would be our peers: in our partition (exact name).
      uint32_t np = 0;
      char** ps = nullptr;
      bool ours_partition = false;
      if (e->qos != nullptr && dds_qget_partition(e->qos, &np, &ps)) {
        for (uint32_t k = 0; k < np; ++k) {
          ours_partition = ours_partition || def.partition == ps[k];
          dds_free(ps[k]);
        }
        dds_free(ps);
      }
      if (!ours_partition) continue;
      auto& [writers, readers] = seen[{e->topic_name, e->type_name}];
      ++(r == pub_info ? writers : readers);
    }
    if (n > 0) dds_return_loan(r, samples.data(), n);
  }
  std::vector<std::string> out;
  for (const auto& [key, count] : seen) {
    const char* want = std::strcmp(key.first.c_str(), kMsgTopic) == 0
                           ? ripsnav_dds_Msg_desc.m_typename
                           : ripsnav_dds_RobotState_desc.m_typename;
    out.push_back("topic " + key.first + " has type '" + key.second + "' instead of '" + want +
                  "' (" + std::to_string(count.first) + " writer(s), " +
                  std::to_string(count.second) + " reader(s))");
  }
  return out;
}

WaitStatus DdsTransport::flush(double timeout_ms) {
  Impl& I = *impl_;
  const auto deadline =
      std::chrono::steady_clock::now() + std::chrono::duration<double, std::milli>(timeout_ms);
  for (dds_entity_t w : {I.msg_writer, I.state_writer}) {
    const double left =
        std::chrono::duration<double, std::nano>(deadline - std::chrono::steady_clock::now())
            .count();
    const dds_return_t rc = dds_wait_for_acks(w, static_cast<dds_duration_t>(std::max(left, 0.0)));
    if (rc == DDS_RETCODE_TIMEOUT) return WaitStatus::Timeout;
    check(rc, "dds_wait_for_acks");
  }
  return WaitStatus::Ready;
}

}  // namespace ripsnav
