#include "coordination/dds/dds_transport_impl.hpp"

namespace ripsnav {

using namespace dds_detail;

// Protocol topic: reliable + keep-all. Keep-last N would let a fast writer overwrite samples
// that a slow reader has not taken yet (the reader's history keeps only N per instance, and
// a keyless topic is one instance), and let the writer replace unacknowledged samples: a burst
// of more than N messages (a broadcast round of a large team) would lose some silently. With
// keep-all the writer blocks instead (flow control, up to kMaxBlocking) and nothing is lost.
// Volatile: no history for late joiners, as the contract asks.
void dds_detail::msg_qos(Qos& q) {
  dds_qset_reliability(q.get(), DDS_RELIABILITY_RELIABLE, kMaxBlocking);
  dds_qset_history(q.get(), DDS_HISTORY_KEEP_ALL, 0);
  dds_qset_durability(q.get(), DDS_DURABILITY_VOLATILE);
}

void DdsTransport::Impl::init_team(const DdsDef& d) {
  RIPSNAV_ASSERT(d.domain_id >= 0 && d.domain_id <= 230, "DDS domain id outside 0 .. 230");
  RIPSNAV_ASSERT(d.robots >= 1, "a team has at least one robot");
  // Ports of index i are 7400 + 250 * domain + 10 + 2i (+1): past 119 they reach the next domain.
  RIPSNAV_ASSERT(d.max_participants >= 1 && d.max_participants <= 100,
                 "max_participants outside 1 .. 100");
  RIPSNAV_ASSERT(d.R >= 0, "R must be >= 0 (infinity: no range filter)");
  RIPSNAV_ASSERT(!d.partition.empty(), "empty DDS partition name");
  def = d;
  local.assign(static_cast<std::size_t>(def.robots), 0);
  for (int r : def.local_robots) {
    check_robot(r);
    RIPSNAV_ASSERT(local[static_cast<std::size_t>(r)] == 0, "local robot listed twice");
    local[static_cast<std::size_t>(r)] = 1;
    ++local_count;
  }
  handlers.resize(static_cast<std::size_t>(def.robots));
  pos.resize(static_cast<std::size_t>(def.robots));
  pos_epoch.assign(static_cast<std::size_t>(def.robots), 0);
  sender_writer.assign(static_cast<std::size_t>(def.robots), 0);
  sender_participant.resize(static_cast<std::size_t>(def.robots));
}

void DdsTransport::Impl::open_domain() {
  std::string source;
  if (def.config_file.empty()) {
    config = dds_loopback_config(def.max_participants);
  } else {
    config = read_config_file(def.config_file);
    source = def.config_file;
  }
  domain = acquire_domain(def.domain_id, config, source, def.max_participants);
}

void DdsTransport::Impl::create_entities() {
  participant =
      Entity(dds_create_participant(def.domain_id, nullptr, nullptr), "dds_create_participant");
  const dds_entity_t p = participant.get();

  Qos part;
  dds_qset_partition1(part.get(), def.partition.c_str());
  const dds_entity_t pub =
      check(dds_create_publisher(p, part.get(), nullptr), "dds_create_publisher");
  const dds_entity_t sub =
      check(dds_create_subscriber(p, part.get(), nullptr), "dds_create_subscriber");
  subscriber = sub;

  // Protocol topic: msg_qos.
  Qos mq;
  msg_qos(mq);
  const dds_entity_t mt =
      check(dds_create_topic(p, &ripsnav_dds_Msg_desc, kMsgTopic, mq.get(), nullptr),
            "dds_create_topic(msg)");
  msg_topic = mt;
  msg_writer = check(dds_create_writer(pub, mt, mq.get(), nullptr), "dds_create_writer(msg)");

  // Robot states: only the latest pose per robot matters (keep-last 1 per key); transient-local
  // so that a process that joins later still gets every robot's last pose.
  Qos sq;
  dds_qset_reliability(sq.get(), DDS_RELIABILITY_RELIABLE, kMaxBlocking);
  dds_qset_history(sq.get(), DDS_HISTORY_KEEP_LAST, 1);
  dds_qset_durability(sq.get(), DDS_DURABILITY_TRANSIENT_LOCAL);
  const dds_entity_t st =
      check(dds_create_topic(p, &ripsnav_dds_RobotState_desc, kStateTopic, sq.get(), nullptr),
            "dds_create_topic(robot_state)");
  state_writer =
      check(dds_create_writer(pub, st, sq.get(), nullptr), "dds_create_writer(robot_state)");
  state_reader =
      check(dds_create_reader(sub, st, sq.get(), nullptr), "dds_create_reader(robot_state)");

  waitset = check(dds_create_waitset(p), "dds_create_waitset");
  const dds_entity_t sc =
      check(dds_create_readcondition(state_reader, DDS_ANY_STATE), "dds_create_readcondition");
  check(dds_waitset_attach(waitset, sc, 1), "dds_waitset_attach");
}

void DdsTransport::Impl::make_msg_reader() {
  Qos mq;
  msg_qos(mq);
  msg_reader =
      check(dds_create_reader(subscriber, msg_topic, mq.get(), nullptr), "dds_create_reader(msg)");
  const dds_entity_t mc =
      check(dds_create_readcondition(msg_reader, DDS_ANY_STATE), "dds_create_readcondition");
  check(dds_waitset_attach(waitset, mc, 0), "dds_waitset_attach");
}

}  // namespace ripsnav
