#include "coordination/decentralized/sim_network.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <utility>

#include "geometry/assert.hpp"
#include "geometry/predicates.hpp"
#include "maps/input_error.hpp"
#include "maps/map_text.hpp"

namespace ripsnav {
namespace {

// Below this team size a linear scan finds broadcast neighbours faster than the grid.
constexpr std::size_t kGridMinRobots = 64;

// Min-heap order: the earliest time first, ties by scheduling order. A functor, so that the
// heap operations inline it (a function pointer costs a call per comparison).
struct Later {
  template <class E>
  bool operator()(const E& a, const E& b) const {
    return a.time > b.time || (a.time == b.time && a.seq > b.seq);
  }
};

// nullptr when l is a valid distribution, else what is wrong (for messages and asserts).
const char* latency_problem(const Latency& l) {
  switch (l.kind) {
    case LatencyKind::Const:
      return std::isfinite(l.a) && l.a >= 0 ? nullptr : "expected MS >= 0 in 'const:MS'";
    case LatencyKind::Uniform:
      return std::isfinite(l.a) && std::isfinite(l.b) && 0 <= l.a && l.a <= l.b
                 ? nullptr
                 : "expected 0 <= LO <= HI in 'uniform:LO:HI'";
    case LatencyKind::Exp:
      return std::isfinite(l.a) && l.a > 0 ? nullptr : "expected MEAN > 0 in 'exp:MEAN'";
  }
  return "unknown latency kind";
}

std::string shortest(double v) {
  char buf[32];
  const auto [end, ec] = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, end);
}

}  // namespace

Latency parse_latency(std::string_view text, const std::string& source) {
  auto fail = [&](const std::string& why, std::string_view got) {
    throw InputError(source, why + ", got " + maptext::quote(got));
  };
  std::vector<std::string_view> parts;
  for (std::size_t start = 0;;) {
    const std::size_t colon = text.find(':', start);
    parts.push_back(text.substr(start, colon == std::string_view::npos ? colon : colon - start));
    if (colon == std::string_view::npos) break;
    start = colon + 1;
  }
  struct Form {
    std::string_view name;
    LatencyKind kind;
    std::size_t values;
    const char* syntax;
    const char* names[2];
  };
  static constexpr Form kForms[] = {
      {"const", LatencyKind::Const, 1, "'const:MS'", {"MS", ""}},
      {"uniform", LatencyKind::Uniform, 2, "'uniform:LO:HI'", {"LO", "HI"}},
      {"exp", LatencyKind::Exp, 1, "'exp:MEAN'", {"MEAN", ""}}};
  const Form* form = nullptr;
  for (const Form& f : kForms)
    if (parts[0] == f.name) form = &f;
  if (!form)
    fail("expected a latency 'const:MS', 'uniform:LO:HI' or 'exp:MEAN' (milliseconds)", text);
  if (parts.size() != form->values + 1)
    fail(std::string("expected ") + form->syntax + " with " +
             (form->values == 1 ? "one value" : "two values"),
         text);
  Latency l;
  l.kind = form->kind;
  double* slot[2] = {&l.a, &l.b};
  l.b = 0.0;
  for (std::size_t i = 0; i < form->values; ++i) {
    const auto v = maptext::parse_double(parts[i + 1]);
    if (!v)
      fail(std::string("expected a number for ") + form->names[i] + " in " + form->syntax,
           parts[i + 1]);
    *slot[i] = *v;
  }
  if (const char* why = latency_problem(l)) fail(why, text);
  return l;
}

std::string to_string(const Latency& l) {
  switch (l.kind) {
    case LatencyKind::Const:
      return "const:" + shortest(l.a);
    case LatencyKind::Uniform:
      return "uniform:" + shortest(l.a) + ":" + shortest(l.b);
    case LatencyKind::Exp:
      return "exp:" + shortest(l.a);
  }
  return "?";
}

TrafficCounts& TrafficCounts::operator+=(const TrafficCounts& o) {
  sent += o.sent;
  links += o.links;
  unreachable += o.unreachable;
  lost += o.lost;
  duplicated += o.duplicated;
  bytes_sent += o.bytes_sent;
  delivered += o.delivered;
  dropped += o.dropped;
  bytes_delivered += o.bytes_delivered;
  return *this;
}

TrafficCounts NetworkCounters::at(int robot, int stage) const {
  if (stage < 0 || static_cast<std::size_t>(stage) >= by_stage.size()) return {};
  return by_stage[static_cast<std::size_t>(stage)][static_cast<std::size_t>(robot)];
}

TrafficCounts NetworkCounters::robot(int robot) const {
  TrafficCounts c;
  for (const auto& s : by_stage) c += s[static_cast<std::size_t>(robot)];
  return c;
}

TrafficCounts NetworkCounters::stage(int stage) const {
  TrafficCounts c;
  if (stage < 0 || static_cast<std::size_t>(stage) >= by_stage.size()) return c;
  for (const TrafficCounts& r : by_stage[static_cast<std::size_t>(stage)]) c += r;
  return c;
}

TrafficCounts NetworkCounters::epoch(std::uint64_t e) const {
  const auto it =
      std::lower_bound(by_epoch.begin(), by_epoch.end(), e,
                       [](const EpochCounts& c, std::uint64_t v) { return c.epoch < v; });
  return it != by_epoch.end() && it->epoch == e ? it->counts : TrafficCounts{};
}

SimNetwork::SimNetwork(int robots, const SimNetworkDef& def) : def_(def), rng_(def.seed) {
  RIPSNAV_ASSERT(robots >= 0, "negative robot count");
  RIPSNAV_ASSERT(def.loss >= 0 && def.loss <= 1, "loss probability outside [0, 1]");
  RIPSNAV_ASSERT(def.dup >= 0 && def.dup <= 1, "dup probability outside [0, 1]");
  RIPSNAV_ASSERT(std::isfinite(def.R) && def.R >= 0, "R must be finite and >= 0");
  RIPSNAV_ASSERT(latency_problem(def.latency) == nullptr, "invalid latency distribution");
  const auto n = static_cast<std::size_t>(robots);
  pos_.assign(n, Vec3::Zero());
  silent_.assign(n, 0);
  handlers_.resize(n);
  reset_counters();
}

void SimNetwork::check_robot(int robot) const {
  RIPSNAV_ASSERT(robot >= 0 && static_cast<std::size_t>(robot) < pos_.size(),
                 "robot id out of range");
}

void SimNetwork::set_positions(std::span<const Vec2> pos) {
  RIPSNAV_ASSERT(pos.size() == pos_.size(), "one position per robot");
  for (std::size_t i = 0; i < pos.size(); ++i) {
    RIPSNAV_ASSERT(pos[i].allFinite(), "non-finite position");
    pos_[i] = Vec3(pos[i][0], pos[i][1], 0.0);
  }
  has_positions_ = true;
  grid_dirty_ = true;
}

void SimNetwork::set_positions(std::span<const Vec3> pos) {
  RIPSNAV_ASSERT(pos.size() == pos_.size(), "one position per robot");
  for (std::size_t i = 0; i < pos.size(); ++i) {
    RIPSNAV_ASSERT(pos[i].allFinite(), "non-finite position");
    pos_[i] = pos[i];
  }
  has_positions_ = true;
  grid_dirty_ = true;
}

void SimNetwork::set_silent(int robot, bool silent) {
  check_robot(robot);
  silent_[static_cast<std::size_t>(robot)] = silent ? 1 : 0;
  grid_dirty_ = true;
}

void SimNetwork::on_receive(int robot, Handler handler) {
  check_robot(robot);
  // Replacing a handler while it runs would destroy the running function.
  RIPSNAV_ASSERT(!delivering_, "on_receive called from a handler");
  handlers_[static_cast<std::size_t>(robot)] = std::move(handler);
}

void SimNetwork::reset_counters() {
  counters_ = NetworkCounters{};
  counters_.robots = robots();
  counters_.last_idle_ms = now_;
  epoch_hint_ = 0;
}

TrafficCounts& SimNetwork::cell(int robot, std::uint8_t stage) {
  auto& bs = counters_.by_stage;
  if (stage >= bs.size())
    bs.resize(std::size_t{stage} + 1, std::vector<TrafficCounts>(pos_.size()));
  return bs[stage][static_cast<std::size_t>(robot)];
}

TrafficCounts& SimNetwork::epoch_cell(std::uint64_t epoch) {
  auto& be = counters_.by_epoch;
  // Nearly all traffic belongs to the current epoch: one comparison instead of a search.
  if (epoch_hint_ < be.size() && be[epoch_hint_].epoch == epoch) return be[epoch_hint_].counts;
  auto it = std::lower_bound(be.begin(), be.end(), epoch,
                             [](const EpochCounts& c, std::uint64_t v) { return c.epoch < v; });
  if (it == be.end() || it->epoch != epoch) it = be.insert(it, EpochCounts{epoch, {}});
  epoch_hint_ = static_cast<std::size_t>(it - be.begin());
  return it->counts;
}

void SimNetwork::count2(int robot, const Message& msg, Field f, Field g, std::uint64_t ng) {
  TrafficCounts& c = cell(robot, msg.stage);
  TrafficCounts& e = epoch_cell(msg.epoch);
  c.*f += 1;
  e.*f += 1;
  counters_.total.*f += 1;
  c.*g += ng;
  e.*g += ng;
  counters_.total.*g += ng;
}

void SimNetwork::count(int robot, const Message& msg, Field f, std::uint64_t n) {
  cell(robot, msg.stage).*f += n;
  epoch_cell(msg.epoch).*f += n;
  counters_.total.*f += n;
}

void SimNetwork::sent_one(int from, const Message& msg) {
  count2(from, msg, &TrafficCounts::sent, &TrafficCounts::bytes_sent, Message::kWireBytes);
  if (counters_.first_send_ms < 0) counters_.first_send_ms = now_;
}

std::uint32_t SimNetwork::acquire(const Message& msg) {
  if (free_.empty()) {
    pool_.push_back(msg);
    refs_.push_back(0);
    return static_cast<std::uint32_t>(pool_.size() - 1);
  }
  const std::uint32_t slot = free_.back();
  free_.pop_back();
  pool_[slot] = msg;
  refs_[slot] = 0;
  return slot;
}

void SimNetwork::release(std::uint32_t slot) {
  if (refs_[slot] == 0) free_.push_back(slot);
}

double SimNetwork::draw_latency(double u) const {
  switch (def_.latency.kind) {
    case LatencyKind::Const:
      return def_.latency.a;
    case LatencyKind::Uniform:
      return def_.latency.a + (def_.latency.b - def_.latency.a) * u;
    case LatencyKind::Exp:
      return -def_.latency.a * std::log1p(-u);  // u < 1: finite
  }
  return 0.0;
}

int SimNetwork::schedule_link(std::uint32_t slot, int from, int to, const Message& msg) {
  // Always four draws per link (see the header): loss and dup do not shift the latencies.
  const double u_loss = rng_.uniform();
  const double u_dup = rng_.uniform();
  const double u_first = rng_.uniform();
  const double u_second = rng_.uniform();
  count(from, msg, &TrafficCounts::links);
  if (u_loss < def_.loss) {
    count(from, msg, &TrafficCounts::lost);
    return 0;
  }
  const int copies = u_dup < def_.dup ? 2 : 1;
  if (copies == 2) count(from, msg, &TrafficCounts::duplicated);
  for (int c = 0; c < copies; ++c) {
    heap_.push(Event{now_ + draw_latency(c == 0 ? u_first : u_second), seq_++, slot, to});
    ++refs_[slot];
  }
  return copies;
}

void SimNetwork::send(int from, int to, const Message& msg) {
  check_robot(from);
  check_robot(to);
  RIPSNAV_ASSERT(from != to, "send to self");
  RIPSNAV_ASSERT(has_positions_, "set_positions before the first send");
  if (silent(from)) return;
  Message m = msg;
  m.sender = from;
  m.receiver = to;
  sent_one(from, m);
  const auto f = static_cast<std::size_t>(from), t = static_cast<std::size_t>(to);
  if (silent(to) || !within<3>(pos_[f], pos_[t], def_.R)) {
    count(from, m, &TrafficCounts::unreachable);
  } else {
    const std::uint32_t slot = acquire(m);
    schedule_link(slot, from, to, m);
    release(slot);
  }
  if (heap_.empty()) counters_.last_idle_ms = now_;
}

// Links only change with positions or silence, which stay fixed for a whole epoch: the lists
// of every robot are built once (ascending ids) and reused by every broadcast.
void SimNetwork::build_links() {
  const std::size_t n = pos_.size();
  link_start_.assign(n + 1, 0);
  link_ids_.clear();
  const bool use_grid = n >= kGridMinRobots && def_.R > 0;
  if (use_grid) grid_.build(pos_, def_.R);
  const Vec3 r = Vec3::Constant(def_.R);
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t first = link_ids_.size();
    const Vec3& p = pos_[i];
    auto consider = [&](int k) {
      if (static_cast<std::size_t>(k) != i && !silent_[static_cast<std::size_t>(k)] &&
          within<3>(p, pos_[static_cast<std::size_t>(k)], def_.R))
        link_ids_.push_back(k);
    };
    if (use_grid) {
      grid_.for_each_in_box(p - r, p + r, consider);
      // Ascending ids: the random draws follow robot ids, not the grid's cell order.
      std::sort(link_ids_.begin() + static_cast<std::ptrdiff_t>(first), link_ids_.end());
    } else {
      for (int k = 0; k < robots(); ++k) consider(k);
    }
    link_start_[i + 1] = link_ids_.size();
  }
  grid_dirty_ = false;
}

std::span<const int> SimNetwork::neighbours(int robot) {
  if (grid_dirty_) build_links();
  const auto i = static_cast<std::size_t>(robot);
  return {link_ids_.data() + link_start_[i], link_start_[i + 1] - link_start_[i]};
}

// The sender side of one radio transmission: stamped and counted once, whatever reaches it.
std::optional<Message> SimNetwork::transmission(int from, const Message& msg) {
  check_robot(from);
  RIPSNAV_ASSERT(has_positions_, "set_positions before the first broadcast");
  if (silent(from)) return std::nullopt;
  Message m = msg;
  m.sender = from;
  m.receiver = kBroadcast;
  sent_one(from, m);
  return m;
}

void SimNetwork::broadcast(int from, const Message& msg) {
  const std::optional<Message> sent = transmission(from, msg);
  if (!sent) return;
  const Message& m = *sent;
  const std::span<const int> nbrs = neighbours(from);
  if (!nbrs.empty()) {
    const std::uint32_t slot = acquire(m);  // one stored message for all receivers
    for (int to : nbrs) schedule_link(slot, from, to, m);
    release(slot);
  }
  if (heap_.empty()) counters_.last_idle_ms = now_;
}

void SimNetwork::multicast(int from, const Message& msg, std::span<const int> receivers) {
  const std::optional<Message> sent = transmission(from, msg);
  if (!sent) return;
  const Message& m = *sent;
  const auto f = static_cast<std::size_t>(from);
  std::uint32_t slot = 0;
  bool stored = false;
  for (const int to : receivers) {
    check_robot(to);
    RIPSNAV_ASSERT(to != from, "multicast lists the sender");
    const auto t = static_cast<std::size_t>(to);
    if (silent_[t] || !within<3>(pos_[f], pos_[t], def_.R)) continue;
    if (!stored) {
      slot = acquire(m);  // one stored message for all receivers
      stored = true;
    }
    schedule_link(slot, from, to, m);
  }
  if (stored) release(slot);
  if (heap_.empty()) counters_.last_idle_ms = now_;
}

void SimNetwork::deliver_next() {
  const Event e = heap_.top();
  heap_.pop();
  now_ = e.time;
  // A copy: handlers may send, which can grow the pool and move its messages.
  const Message m = pool_[e.slot];
  --refs_[e.slot];
  release(e.slot);
  if (heap_.empty()) counters_.last_idle_ms = now_;
  const auto to = static_cast<std::size_t>(e.to);
  if (silent_[to]) {
    count(e.to, m, &TrafficCounts::dropped);
    return;
  }
  count2(e.to, m, &TrafficCounts::delivered, &TrafficCounts::bytes_delivered, Message::kWireBytes);
  if (handlers_[to]) {
    struct Guard {  // also reset when a handler throws
      bool& flag;
      ~Guard() { flag = false; }
    } guard{delivering_};
    delivering_ = true;
    handlers_[to](m);
  }
}

void SimNetwork::call_at(double t_ms, std::function<void()> fn) {
  RIPSNAV_ASSERT(!std::isnan(t_ms), "timer at NaN");
  std::uint32_t slot;
  if (!timer_free_.empty()) {
    slot = timer_free_.back();
    timer_free_.pop_back();
    timer_fns_[slot] = std::move(fn);
  } else {
    slot = static_cast<std::uint32_t>(timer_fns_.size());
    timer_fns_.push_back(std::move(fn));
  }
  timers_.push_back(Timer{std::max(t_ms, now_), seq_++, slot});
  std::push_heap(timers_.begin(), timers_.end(), Later{});
}

bool SimNetwork::timer_first() {
  if (timers_.empty()) return false;
  if (heap_.empty()) return true;
  const Timer& t = timers_.front();
  const Event& e = heap_.top();
  return t.time < e.time || (t.time == e.time && t.seq < e.seq);
}

void SimNetwork::fire_next_timer() {
  std::pop_heap(timers_.begin(), timers_.end(), Later{});
  const Timer t = timers_.back();
  timers_.pop_back();
  now_ = t.time;
  std::function<void()> fn = std::move(timer_fns_[t.slot]);
  timer_fns_[t.slot] = nullptr;
  timer_free_.push_back(t.slot);
  struct Guard {
    bool& flag;
    ~Guard() { flag = false; }
  } guard{delivering_};
  delivering_ = true;
  fn();
}

RunStatus SimNetwork::run_until_idle(std::uint64_t max_events) {
  RIPSNAV_ASSERT(!delivering_, "run_until_idle called from a handler");
  for (std::uint64_t n = 0; !idle(); ++n) {
    if (n == max_events) return RunStatus::EventLimit;
    if (timer_first()) fire_next_timer();
    else deliver_next();
  }
  return RunStatus::Idle;
}

void SimNetwork::step_until(double t) {
  RIPSNAV_ASSERT(!delivering_, "step_until called from a handler");
  RIPSNAV_ASSERT(std::isfinite(t) && t >= now_, "step_until into the past");
  while (true) {
    if (timer_first() && timers_.front().time <= t) fire_next_timer();
    else if (!heap_.empty() && heap_.top().time <= t) deliver_next();
    else break;
  }
  now_ = t;
}

}  // namespace ripsnav
