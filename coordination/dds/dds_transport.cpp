#include "coordination/dds/dds_transport.hpp"

#include <dds/dds.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <mutex>
#include <sstream>
#include <thread>
#include <utility>

#include "geometry/assert.hpp"
#include "geometry/predicates.hpp"
#include "maps/input_error.hpp"
#include "ripsnav_msgs.h"

namespace ripsnav {
namespace {

constexpr const char* kMsgTopic = "rt/ripsnav/msg";
constexpr const char* kStateTopic = "rt/ripsnav/robot_state";
// How long dds_write may block when the writer's history is full of unacknowledged samples
// (keep-all flow control) before send reports an error instead of hanging forever.
constexpr dds_duration_t kMaxBlocking = DDS_SECS(10);
constexpr std::size_t kTakeBatch = 64;

// ---- RAII over the C API -------------------------------------------------------------------

// Negative return codes become DdsError("what: <dds_strretcode>").
dds_return_t check(dds_return_t rc, const char* what) {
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

// Protocol topic: reliable + keep-all. Keep-last N would let a fast writer overwrite samples
// that a slow reader has not taken yet (the reader's history keeps only N per instance, and
// a keyless topic is one instance), and let the writer replace unacknowledged samples: a burst
// of more than N messages (a broadcast round of a large team) would lose some silently. With
// keep-all the writer blocks instead (flow control, up to kMaxBlocking) and nothing is lost.
// Volatile: no history for late joiners, as the contract asks.
void msg_qos(Qos& q) {
  dds_qset_reliability(q.get(), DDS_RELIABILITY_RELIABLE, kMaxBlocking);
  dds_qset_history(q.get(), DDS_HISTORY_KEEP_ALL, 0);
  dds_qset_durability(q.get(), DDS_DURABILITY_VOLATILE);
}

// ---- One domain per process and domain id --------------------------------------------------

// Cyclone creates a domain once per process (a second dds_create_domain fails), so the
// transports of one process share it; the last one deletes it.
struct Domain;
// Recursive: the last reference may be dropped inside acquire_domain, which holds the lock.
std::recursive_mutex g_domains_mu;
std::map<int, std::weak_ptr<Domain>> g_domains;

struct Domain {
  Entity handle;
  std::string config;
  // Deleted under the lock, so that a transport created meanwhile in another thread does not
  // see the registry entry expired while Cyclone still has the domain (and fail to recreate it).
  ~Domain() {
    std::lock_guard lock(g_domains_mu);
    handle.reset();
  }
};

std::string read_config_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "cannot read the Cyclone DDS configuration file");
  std::stringstream ss;
  ss << in.rdbuf();
  if (in.bad()) throw InputError(path, "cannot read the Cyclone DDS configuration file");
  std::string text = ss.str();
  if (text.find('<') == std::string::npos)
    throw InputError(path, "not a Cyclone DDS XML configuration (no '<CycloneDDS>' element)");
  return text;
}

// An inherited CYCLONEDDS_URI would silently route traffic over whatever it names; we never
// want that. dds_create_domain with an explicit config does not read it, but implicit domain
// creation elsewhere in the process would, so it is removed (with one warning line). Called
// with the registry lock held, normally before Cyclone has started any thread that reads it.
void drop_inherited_uri() {
  const char* uri = std::getenv("CYCLONEDDS_URI");
  if (uri == nullptr) return;
  std::fprintf(stderr,
               "ripsnav: warning: ignoring CYCLONEDDS_URI (use DdsDef::config_file for another "
               "Cyclone DDS configuration)\n");
  ::unsetenv("CYCLONEDDS_URI");
}

// Cyclone reports why a domain cannot be created only in its log (dds_create_domain returns a
// bare DDS_RETCODE_ERROR). While one is created, its log lines are captured instead of printed,
// so that the failure becomes one line of ours; on success they are printed as Cyclone would.
// The sink is process-wide: lines of other domains' threads in that window are captured (and
// printed) too. Called with the registry lock held, so captures never nest.
class LogCapture {
 public:
  LogCapture() { dds_set_log_sink(&LogCapture::sink, this); }
  ~LogCapture() { dds_set_log_sink(nullptr, nullptr); }
  LogCapture(const LogCapture&) = delete;
  LogCapture& operator=(const LogCapture&) = delete;
  // The captured lines (trailing white space removed); restores the default sink first.
  std::vector<std::string> finish() {
    dds_set_log_sink(nullptr, nullptr);  // synchronous: no callback runs after this
    return std::move(lines_);
  }

 private:
  static void sink(void* self, const dds_log_data_t* d) {
    std::string line(d->message, d->size);
    while (!line.empty() && std::isspace(static_cast<unsigned char>(line.back()))) line.pop_back();
    auto* c = static_cast<LogCapture*>(self);
    std::lock_guard lock(c->mu_);
    c->lines_.push_back(std::move(line));
  }
  std::mutex mu_;
  std::vector<std::string> lines_;
};

// "config: ... (CYCLONEDDS_URI+0 line 1)": Cyclone names the XML it was given after the
// environment variable even when it came from dds_create_domain (here: the file's text).
std::string tidy_cyclone_line(std::string line) {
  const std::string uri = "CYCLONEDDS_URI+0 line";
  if (auto at = line.find(uri); at != std::string::npos) line.replace(at, uri.size(), "line");
  return line;
}

// The one-line reason a dds_create_domain failed, from Cyclone's log lines.
[[noreturn]] void throw_domain_error(int domain_id, int max_participants,
                                     const std::string& source, dds_return_t rc,
                                     const std::vector<std::string>& log) {
  const std::string file = source.empty() ? "built-in DDS config" : source;
  const std::string domain = "DDS domain " + std::to_string(domain_id);
  for (const std::string& l : log) {
    // A fixed <ParticipantIndex> whose unicast ports another socket of this host holds.
    int d = 0, index = 0;
    unsigned disc = 0, data = 0;
    const auto at = l.find("failed to create unicast sockets for domain");
    if (at != std::string::npos &&
        std::sscanf(l.c_str() + at,
                    "failed to create unicast sockets for domain %d participant index %d "
                    "(ports %u, %u)",
                    &d, &index, &disc, &data) == 4)
      throw InputError(file, domain + ": participant index " + std::to_string(index) +
                                 " is already in use on this host (UDP port " +
                                 std::to_string(disc) + " or " + std::to_string(data) +
                                 " is bound by another process, e.g. a DDS participant with the "
                                 "same fixed <ParticipantIndex>); use another index, "
                                 "<ParticipantIndex>auto</ParticipantIndex> or another domain");
    // ParticipantIndex auto, and every index up to MaxAutoParticipantIndex is taken.
    if (l.find("Failed to find a free participant index") != std::string::npos) {
      const std::string range =
          source.empty() ? " (0 .. " + std::to_string(max_participants) + ", UDP ports " +
                               std::to_string(7410 + 250 * domain_id) + " .. " +
                               std::to_string(7411 + 250 * domain_id + 2 * max_participants) + ")"
                         : " up to its MaxAutoParticipantIndex";
      throw InputError(file, domain + ": no free participant index" + range +
                                 ": all are in use on this host (other DDS processes of this "
                                 "domain, or other programs on those ports); stop them, or use "
                                 "another domain or more participants");
    }
  }
  std::string why;  // Cyclone's own explanation, e.g. an unknown element
  for (const std::string& l : log) why += (why.empty() ? "" : "; ") + tidy_cyclone_line(l);
  if (why.empty()) why = dds_strretcode(rc);
  if (source.empty())
    throw DdsError("dds_create_domain(" + std::to_string(domain_id) +
                   ") with the built-in loopback config: " + why);
  throw InputError(source, "Cyclone DDS rejected this configuration for " + domain + " (" + why +
                               ")");
}

// `source` names the config in errors: the file, or empty for the built-in one.
std::shared_ptr<Domain> acquire_domain(int domain_id, const std::string& config,
                                       const std::string& source, int max_participants) {
  std::lock_guard lock(g_domains_mu);
  drop_inherited_uri();
  if (auto d = g_domains[domain_id].lock()) {
    // Same process, same domain: one config only (Cyclone cannot reconfigure a live domain).
    if (d->config != config)
      throw InputError(source.empty() ? "built-in DDS config" : source,
                       "DDS domain " + std::to_string(domain_id) +
                           " already exists in this process with another configuration");
    return d;
  }
  // Must come before any participant: a participant of a domain that does not exist yet makes
  // Cyclone create it implicitly with its default config, on every interface.
  LogCapture capture;
  const dds_entity_t h = dds_create_domain(domain_id, config.c_str());
  const std::vector<std::string> log = capture.finish();
  if (h < 0) throw_domain_error(domain_id, max_participants, source, h, log);
  for (const std::string& l : log) std::fprintf(stderr, "%s\n", l.c_str());
  auto d = std::make_shared<Domain>();
  d->handle = Entity(h, "dds_create_domain");
  d->config = config;
  g_domains[domain_id] = d;
  return d;
}

}  // namespace

std::string dds_loopback_config(int max_participants) {
  // Unicast on 127.0.0.1 only. AllowMulticast=false also turns off multicast discovery, so
  // participants find each other through the peer list: SPDP goes to the unicast ports of
  // participant indices 0 .. MaxAutoParticipantIndex on 127.0.0.1. DontRoute sets SO_DONTROUTE:
  // even a misrouted packet cannot go through a gateway.
  std::string xml =
      "<CycloneDDS><Domain>"
      "<General>"
      "<Interfaces><NetworkInterface address=\"127.0.0.1\" multicast=\"false\"/></Interfaces>"
      "<AllowMulticast>false</AllowMulticast>"
      "<DontRoute>true</DontRoute>"
      "</General>"
      "<Discovery>"
      "<ParticipantIndex>auto</ParticipantIndex>"
      "<MaxAutoParticipantIndex>" +
      std::to_string(max_participants) +
      "</MaxAutoParticipantIndex>"
      "<Peers><Peer Address=\"127.0.0.1\"/></Peers>"
      "</Discovery>"
      "</Domain></CycloneDDS>";
  return xml;
}

struct DdsTransport::Impl {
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
  void write(int from, std::int32_t to, const Message& m);
  void make_msg_reader();
  void note_sender(int sender, dds_instance_handle_t writer);
  std::size_t take_states();
  std::size_t take_messages(std::size_t max_samples, std::size_t& delivered);
  void deliver(const ripsnav_dds_Msg& s, std::size_t& delivered);
  void deliver_to(int robot, const ripsnav_dds_Msg& s, std::size_t& delivered);
  std::vector<std::string> foreign_types();
};

DdsTransport::DdsTransport(const DdsDef& def) : impl_(std::make_unique<Impl>()) {
  Impl& I = *impl_;
  RIPSNAV_ASSERT(def.domain_id >= 0 && def.domain_id <= 230, "DDS domain id outside 0 .. 230");
  RIPSNAV_ASSERT(def.robots >= 1, "a team has at least one robot");
  // Ports of index i are 7400 + 250 * domain + 10 + 2i (+1): past 119 they reach the next domain.
  RIPSNAV_ASSERT(def.max_participants >= 1 && def.max_participants <= 100,
                 "max_participants outside 1 .. 100");
  RIPSNAV_ASSERT(def.R >= 0, "R must be >= 0 (infinity: no range filter)");
  RIPSNAV_ASSERT(!def.partition.empty(), "empty DDS partition name");
  I.def = def;
  I.local.assign(static_cast<std::size_t>(def.robots), 0);
  for (int r : def.local_robots) {
    I.check_robot(r);
    RIPSNAV_ASSERT(I.local[static_cast<std::size_t>(r)] == 0, "local robot listed twice");
    I.local[static_cast<std::size_t>(r)] = 1;
  }
  I.handlers.resize(static_cast<std::size_t>(def.robots));
  I.pos.resize(static_cast<std::size_t>(def.robots));
  I.pos_epoch.assign(static_cast<std::size_t>(def.robots), 0);
  I.sender_writer.assign(static_cast<std::size_t>(def.robots), 0);
  I.sender_participant.resize(static_cast<std::size_t>(def.robots));

  std::string source;
  if (def.config_file.empty()) {
    I.config = dds_loopback_config(def.max_participants);
  } else {
    I.config = read_config_file(def.config_file);
    source = def.config_file;
  }
  I.domain = acquire_domain(def.domain_id, I.config, source, def.max_participants);
  I.participant =
      Entity(dds_create_participant(def.domain_id, nullptr, nullptr), "dds_create_participant");
  const dds_entity_t p = I.participant.get();

  Qos part;
  dds_qset_partition1(part.get(), def.partition.c_str());
  const dds_entity_t pub =
      check(dds_create_publisher(p, part.get(), nullptr), "dds_create_publisher");
  const dds_entity_t sub =
      check(dds_create_subscriber(p, part.get(), nullptr), "dds_create_subscriber");
  I.subscriber = sub;

  // Protocol topic: msg_qos.
  Qos mq;
  msg_qos(mq);
  const dds_entity_t mt =
      check(dds_create_topic(p, &ripsnav_dds_Msg_desc, kMsgTopic, mq.get(), nullptr),
            "dds_create_topic(msg)");
  I.msg_topic = mt;
  I.msg_writer = check(dds_create_writer(pub, mt, mq.get(), nullptr), "dds_create_writer(msg)");

  // Robot states: only the latest pose per robot matters (keep-last 1 per key); transient-local
  // so that a process that joins later still gets every robot's last pose.
  Qos sq;
  dds_qset_reliability(sq.get(), DDS_RELIABILITY_RELIABLE, kMaxBlocking);
  dds_qset_history(sq.get(), DDS_HISTORY_KEEP_LAST, 1);
  dds_qset_durability(sq.get(), DDS_DURABILITY_TRANSIENT_LOCAL);
  const dds_entity_t st =
      check(dds_create_topic(p, &ripsnav_dds_RobotState_desc, kStateTopic, sq.get(), nullptr),
            "dds_create_topic(robot_state)");
  I.state_writer =
      check(dds_create_writer(pub, st, sq.get(), nullptr), "dds_create_writer(robot_state)");
  I.state_reader =
      check(dds_create_reader(sub, st, sq.get(), nullptr), "dds_create_reader(robot_state)");

  I.waitset = check(dds_create_waitset(p), "dds_create_waitset");
  const dds_entity_t sc =
      check(dds_create_readcondition(I.state_reader, DDS_ANY_STATE), "dds_create_readcondition");
  check(dds_waitset_attach(I.waitset, sc, 1), "dds_waitset_attach");
  if (def.open_reader) I.make_msg_reader();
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

void DdsTransport::open_reader() {
  if (impl_->msg_reader == 0) impl_->make_msg_reader();
}

DdsTransport::~DdsTransport() = default;

int DdsTransport::robots() const { return impl_->def.robots; }

void DdsTransport::Impl::write(int from, std::int32_t to, const Message& m) {
  check_local(from);
  ripsnav_dds_Msg s{};
  // The transport stamps sender and receiver (transport.hpp): the caller's fields are ignored.
  s.sender = from;
  s.receiver = to;
  s.epoch = m.epoch;
  s.stage = m.stage;
  std::copy(m.values.begin(), m.values.end(), s.values);
  std::copy(m.ids.begin(), m.ids.end(), s.ids);
  check(dds_write(msg_writer, &s), "dds_write(msg)");
  ++counters.sent;
}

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
  Message m;
  m.sender = s.sender;
  m.receiver = s.receiver;
  m.epoch = s.epoch;
  m.stage = s.stage;
  std::copy(std::begin(s.values), std::end(s.values), m.values.begin());
  std::copy(std::begin(s.ids), std::end(s.ids), m.ids.begin());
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
    // Handlers may send; their samples to local robots land in the reader, not in `buf`.
    for (dds_return_t i = 0; i < n; ++i) {
      if (!info[static_cast<std::size_t>(i)].valid_data) continue;
      ++counters.taken;
      note_sender(buf[static_cast<std::size_t>(i)].sender,
                  info[static_cast<std::size_t>(i)].publication_handle);
      deliver(buf[static_cast<std::size_t>(i)], delivered);
    }
    total += static_cast<std::size_t>(n);
    if (n == 0) break;  // not n < want: the handlers of this batch may have sent to local robots
  }
  return total;
}

std::size_t DdsTransport::poll(double timeout_ms, std::size_t max_samples) {
  Impl& I = *impl_;
  if (timeout_ms > 0) {
    const auto ns = static_cast<dds_duration_t>(std::min(timeout_ms, 1e9) * 1e6);
    check(dds_waitset_wait(I.waitset, nullptr, 0, ns), "dds_waitset_wait");
  }
  // States first: a pose published before a message should decide that message's range.
  I.take_states();
  std::size_t delivered = 0;
  I.take_messages(max_samples, delivered);
  return delivered;
}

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
    const dds_return_t n = check(dds_read(r, samples.data(), info.data(), kMax, kMax),
                                 "dds_read(built-in endpoints)");
    for (dds_return_t i = 0; i < n; ++i) {
      if (!info[static_cast<std::size_t>(i)].valid_data) continue;
      const auto* e = static_cast<const dds_builtintopic_endpoint_t*>(samples[static_cast<std::size_t>(i)]);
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

std::optional<std::uint64_t> DdsTransport::state_epoch(int robot) const {
  impl_->check_robot(robot);
  if (!impl_->pos[static_cast<std::size_t>(robot)]) return std::nullopt;
  return impl_->pos_epoch[static_cast<std::size_t>(robot)];
}

const DdsCounters& DdsTransport::counters() const { return impl_->counters; }
const DdsDef& DdsTransport::def() const { return impl_->def; }
const std::string& DdsTransport::domain_config() const { return impl_->config; }

}  // namespace ripsnav
