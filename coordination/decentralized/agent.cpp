#include "coordination/decentralized/agent.hpp"

#include <algorithm>
#include <climits>
#include <cmath>
#include <limits>
#include <bit>
#include <optional>
#include <string>

#include "geometry/assert.hpp"
#include "geometry/predicates.hpp"
#include "geometry/virtual_node.hpp"

namespace ripsnav {

const char* to_string(Stage s) {
  switch (s) {
    case Stage::Discover: return "discover";
    case Stage::Tree: return "tree";
    case Stage::Frontier: return "frontier";
    case Stage::Tail: return "tail";
    case Stage::Path: return "path";
    case Stage::Degenerate: return "degenerate";
  }
  return "?";
}

namespace {

// Message type in ids[5]; ids[6], ids[7] belong to the link layer.
enum Mt : std::int32_t {
  kHello = 1,
  kFlags,
  kVisited,
  kToken,
  kBounce,
  kReturn,
  kDown,
  kUp,
  kDepth,
  kDsAck,
  kParent,
  kPathOk,
  kPrepare,
  kCommit,
  kReady,
  kCons,     // flooding consensus (Consensus::Flood): a robot's best candidate key
  kConsAck,  // its Dijkstra-Scholten acknowledgment
};
// Rounds on the aggregation tree.
enum Rk : int { kQuery = 1, kCheck, kBfs, kTreeRound, kCap, kDecide, kLabel, kCount, kWave, kFlood };
// Waves of the hop-tree flood's termination detection before the root gives the step up.
constexpr int kMaxWaves = 256;
constexpr int kMotion = 0, kPush = 1;  // the two hop-tree graphs
constexpr int kLabels = 2;             // the motion-component flood (its value is a label)
constexpr std::uint8_t kLos = 1, kClear = 2, kPushOk = 4;
constexpr int kInf = INT_MAX;
constexpr int kFlagsPerChunk = 16;
constexpr double kIdShift = 67108864.0;  // 2^26: two robot ids per FLAGS double
// CHECK witness bits.
constexpr int kObstacle = 1, kOverlap = 2, kCuts = 4;
constexpr int kViewerShift = 3, kHeadShift = 6, kAnchorShift = 9;

// Packs round kind, part, candidate kind/side/sample and "has" into ids[3].
std::int32_t pack(int rk, int part, const CandidateKey& k, bool has) {
  return rk | (part << 4) | (int(k.kind) << 6) | ((int(k.side) + 1) << 8) | (int(has) << 10) |
         (k.sample << 11);
}
int rk_of(std::int32_t v) { return v & 15; }
int part_of(std::int32_t v) { return (v >> 4) & 3; }
bool has_of(std::int32_t v) { return ((v >> 10) & 1) != 0; }
void unpack_key(std::int32_t v, CandidateKey& k) {
  k.kind = static_cast<std::int8_t>((v >> 6) & 3);
  k.side = static_cast<std::int8_t>(((v >> 8) & 3) - 1);
  k.sample = v >> 11;
}

// Leaf order of the tail search: deeper first, then farther from the goal, then lower id.
// The bridge pass (planner.cpp) orders by the heuristic first: farther from the goal, deeper, id.
struct LeafKey {
  int depth = 0;
  double h = 0;
  int id = -1;
  bool bridge = false;
  bool before(const LeafKey& o) const {
    if (bridge) {
      if (h != o.h) return h > o.h;
      if (depth != o.depth) return depth > o.depth;
      return id < o.id;
    }
    if (depth != o.depth) return depth > o.depth;
    if (h != o.h) return h > o.h;
    return id < o.id;
  }
};

}  // namespace

template <int D>
struct Agent<D>::Impl {
  struct Nbr {
    int id;
    Vec<D> p;
    double h;
    std::uint8_t half = 0;    // my half of the edge facts
    std::uint8_t theirs = 0;  // theirs, from FLAGS
    std::uint8_t flags = 0;   // AND of both
    std::uint64_t chunks_got = 0;  // bit per FLAGS chunk received
    int chunks_total = -1;
    bool lists_me = false;
  };
  struct Cand {
    CandidateKey key;
    Vec<D> p;
  };
  // The candidate of the current CHECK / tail rounds, as every robot received it.
  struct Current {
    CandidateKey key;
    Vec<D> p = Vec<D>::Zero();
    int nv = 0;
    std::array<Vec<D>, 3> verts{};
    int serial = -1;  // round number of its CHECK
  };
  struct Bfs {
    int depth = kInf;
    std::vector<int> nd;  // per graph neighbour: least depth heard
    int deficit = 0;
    int ds_parent = -2;  // -2 idle, -1 the virtual root (a viewer), else a neighbour id
    bool capable = false;
    bool root_done = false;
    bool send_pending = false;  // an improvement waits for its coalesced send
    int send_gen = 0;
  };
  struct Tree {  // the hop tree of one graph, once its depths are final
    bool active = false;
    int parent = -1;
    int expect = 0;  // neighbours one level deeper, whose PARENT we wait for
    int heard = 0;
    int children = 0;
    std::vector<int> child_ids;
    bool leaf_known = false;
    std::optional<bool> path_ok;
    bool pathok_sent = false;
    std::vector<std::pair<int, bool>> early_pathok;  // PATHOK before our parent was known
  };

  int id, n;
  AgentDef def;
  const LocalSensor<D>& sensor;
  const GoalHeuristic<D>* h;
  AgentNet& net;
  Actuator<D>& act;

  std::uint64_t epoch = 0;
  int root = 0;
  bool poisoned = false;
  Vec<D> pos;
  double hv = 0;

  // Stage 1
  std::vector<Nbr> nbrs;  // sorted by id
  bool flags_ready = false;
  std::size_t nbrs_complete = 0;  // neighbours whose FLAGS chunks all arrived
  std::vector<int> comm_ids, sens, graph_nbrs[2];  // ids ascending; graph 0 motion, 1 push
  std::vector<Message> deferred;                   // tree-stage messages before flags_ready
  int owned_fences = 0;

  // Stage 2: DFS
  int disc = -1, low = 0, dfs_parent = -1, counter = 0;
  std::vector<int> sens_disc;  // per sens index, -1 unknown
  std::vector<std::uint8_t> sens_child;
  std::vector<int> dfs_children;
  std::size_t next_try = 0;
  int trying = -1, trying_disc = -1;
  bool is_cut = false;
  double agg[4] = {0, 0, 0, 0};  // subtree: robots, motion edges, push edges, fences

  // Rounds
  int round = -1, round_kind = 0;
  std::vector<Message> down_parts;
  int down_expected = 0;
  int ups_pending = 0;
  std::vector<std::vector<Message>> up_parts;  // per child index
  bool own_ready = false, up_sent = false;
  // accumulators
  std::optional<Cand> q_best;
  std::array<Vec<D>, 3> q_verts{};
  int q_nv = 0;
  int check_bits = 0;
  bool bfs_capable = false;
  // Hop-tree flood: DEPTH links sent and received this CHECK (termination by counting waves).
  double flood_sent = 0, flood_recv = 0;
  double acc_sent = 0, acc_recv = 0;  // a wave's subtree sums
  int acc_pending = 0;
  // Root: the previous wave's sums, and the waves so far.
  double wave_sent = -1, wave_recv = -1;
  int wave_pending = 1, waves = 0;
  std::optional<LeafKey> t_best;
  int t_count = 0;
  int cap_count = 0;
  int round_graph = 0;
  LeafKey cap_key;

  // Candidates owned (lowest vertex of the simplex), per kind index, sorted; built lazily.
  std::vector<Cand> owned[3];
  bool owned_built[3] = {false, false, false};

  // Flooding consensus on the least candidate key (Consensus::Flood), one per kFlood round.
  struct Cons {
    int ds_parent = -2;  // -2 idle, -1 the initiator (the root), else the engaging neighbour
    int deficit = 0;
    bool sent = false;
    bool has = false;
    CandidateKey key;
  };
  Cons cons;
  std::vector<Message> cons_early;  // kCons of a round this robot has not started yet

  Current cur;
  int viewers = 0, head_block = 0, anchors = 0;
  Bfs bfs[3];  // motion, push, motion-component labels
  int mlabel = -1;  // my motion component: the least id in it (bridge pass only)
  bool bridging = false;  // every robot: the current rounds belong to the bridge pass
  int slot_labels[3] = {-1, -1, -1};
  int count_acc = 0;
  Tree tree[2];

  // Stage 5
  int path_graph = 0, path_child = -1;

  // Root controller
  int ki = 0, searched = 0, examined = 0;
  bool has_last = false;
  CandidateKey last;
  std::vector<int> graphs_left;
  std::uint64_t push_edges = 0, motion_edges = 0;

  Impl(int id_, int n_, const AgentDef& d, const LocalSensor<D>& s, const GoalHeuristic<D>& h_,
       AgentNet& net_, Actuator<D>& a)
      : id(id_), n(n_), def(d), sensor(s), h(&h_), net(net_), act(a) {
    RIPSNAV_ASSERT(n_ >= 1 && n_ <= (1 << 26), "team size outside 1..2^26 (FLAGS packs two ids per double)");
  }

  Message msg(Stage st, Mt t) const {
    Message m;
    m.epoch = epoch;
    m.stage = static_cast<std::uint8_t>(st);
    m.ids[5] = t;
    return m;
  }
  Stage cand_stage() const { return ki == 0 ? Stage::Frontier : Stage::Degenerate; }
  const Nbr* nbr(int j) const {
    auto it = std::lower_bound(nbrs.begin(), nbrs.end(), j, [](const Nbr& a, int b) { return a.id < b; });
    return it != nbrs.end() && it->id == j ? &*it : nullptr;
  }
  Nbr* nbr(int j) { return const_cast<Nbr*>(std::as_const(*this).nbr(j)); }
  static int index_of(const std::vector<int>& v, int j) {
    auto it = std::lower_bound(v.begin(), v.end(), j);
    return it != v.end() && *it == j ? static_cast<int>(it - v.begin()) : -1;
  }
  // Some known body other than skip_a, skip_b within c of segment [a,b] (strict: < c).
  bool known_body_near(const Vec<D>& a, const Vec<D>& b, double c, bool strict, int skip_a,
                       int skip_b) const {
    const SegmentBox<D> box(a, b, c);
    const auto near = [&](const Vec<D>& q) {
      if (box.far(q)) return false;
      const Sign s = compare_point_segment_distance<D>(q, a, b, c);
      return strict ? s == Sign::Negative : s != Sign::Positive;
    };
    if (id != skip_a && id != skip_b && near(pos)) return true;
    for (const Nbr& w : nbrs)
      if (w.id != skip_a && w.id != skip_b && near(w.p)) return true;
    return false;
  }

  // ---------------------------------------------------------------- stage 1: discovery
  void begin(std::uint64_t e, int roster_min) {
    epoch = e;
    root = roster_min;
    poisoned = false;
    flags_sent_ = false;
    pos = sensor.self();
    hv = h->value(pos);
    nbrs.clear();
    nbrs_complete = 0;
    flags_ready = false;
    comm_ids.clear();
    sens.clear();
    graph_nbrs[0].clear();
    graph_nbrs[1].clear();
    deferred.clear();
    owned_fences = 0;
    disc = -1;
    low = 0;
    dfs_parent = -1;
    counter = 0;
    sens_disc.clear();
    sens_child.clear();
    dfs_children.clear();
    next_try = 0;
    trying = -1;
    is_cut = false;
    std::fill(std::begin(agg), std::end(agg), 0.0);
    round = -1;
    for (int k = 0; k < 3; ++k) {
      owned[k].clear();
      owned_built[k] = false;
    }
    cur = Current{};
    for (Bfs& b : bfs) b = Bfs{};
    for (Tree& t : tree) t = Tree{};
    for (auto& pp : pending_parent) pp.clear();
    cons = Cons{};
    cons_early.clear();
    bridging = false;
    mlabel = -1;
    down_parts.clear();
    round_kind = 0;
    round_started = false;
    up_sent = false;
    own_ready = false;
    ki = searched = examined = 0;
    has_last = false;
    path_child = -1;
    Message m = msg(Stage::Discover, kHello);
    for (int d = 0; d < D; ++d) m.values[static_cast<std::size_t>(d)] = pos[d];
    m.values[3] = hv;
    const double L = def.latency_bound_ms;
    const double t0 = net.now();
    net.broadcast(m);
    for (int k = 1; k < def.hello_repeats; ++k)
      net.call_at(t0 + k * L, [this, e, m] {
        if (epoch == e) net.broadcast(m);
      });
    // Strictly after the last copy can arrive (equal times would order by scheduling).
    const double window = def.hello_repeats * L + std::max(1e-3, 1e-3 * L);
    net.call_at(t0 + window, [this, e] {
      if (epoch == e) send_flags();
    });
  }

  void on_hello(const Message& m) {
    if (nbr(m.sender) != nullptr) return;  // a repeat
    if (flags_sent_) {                   // too late: our FLAGS did not cover this robot
      poison();
      return;
    }
    Nbr w;
    w.id = m.sender;
    for (int d = 0; d < D; ++d) w.p[d] = m.values[static_cast<std::size_t>(d)];
    w.h = m.values[3];
    auto it = std::lower_bound(nbrs.begin(), nbrs.end(), w.id, [](const Nbr& a, int b) { return a.id < b; });
    nbrs.insert(it, w);
  }
  bool flags_sent_ = false;

  // Obstacle answers of last epoch's edges: obstacles do not move, so an edge whose two ends are
  // where they were keeps its sight and swept clearance (a real robot would not re-scan either).
  struct EdgeMemo {
    int id;
    Vec<D> self, other;
    bool sight, swept;
  };
  std::vector<EdgeMemo> memo, memo_next;
  const EdgeMemo* recall(int j, const Vec<D>& other) const {
    auto it = std::lower_bound(memo.begin(), memo.end(), j, [](const EdgeMemo& a, int b) { return a.id < b; });
    if (it == memo.end() || it->id != j || it->self != pos || it->other != other) return nullptr;
    return &*it;
  }

  // Last epoch's view, for the robots whose neighbourhood did not move: my halves of the edge
  // facts (they depend on my position, the positions I heard and the static obstacles) and my
  // fence candidates. A real robot would not re-scan what it saw still.
  struct Seen {
    int id;
    Vec<D> p;
    bool operator==(const Seen&) const = default;
  };
  std::vector<Seen> seen_prev, seen_now;
  Vec<D> pos_prev = Vec<D>::Constant(std::numeric_limits<double>::quiet_NaN());
  std::vector<std::uint8_t> halves_prev;
  bool same_neighbourhood = false;
  std::vector<Cand> memo_fences;
  int memo_owned_fences = 0;
  std::vector<int> memo_sens;
  std::uint64_t h_gen = 0, memo_h_gen = 0;
  bool memo_fences_valid = false;

  // One pass over the known bodies but mine and the other end's: none within r of the edge
  // (sight), and none strictly within 2r (push clearance; only asked when the first holds).
  std::pair<bool, bool> bodies_clear_of_edge(const Vec<D>& b, int skip) const {
    const double r = def.robot.radius;
    const SegmentBox<D> box(pos, b, 2 * r);
    bool push = true;
    for (const Nbr& w : nbrs) {
      if (w.id == skip || box.far(w.p)) continue;
      if (compare_point_segment_distance<D>(w.p, pos, b, r) != Sign::Positive) return {false, false};
      if (push && compare_point_segment_distance<D>(w.p, pos, b, 2 * r) == Sign::Negative) push = false;
    }
    return {true, push};
  }

  // My half of each edge's facts: sight (no obstacle, no known body within r), swept clearance,
  // and 2r clearance from every known body. Bodies that matter lie within R of an endpoint.
  void send_flags() {
    flags_sent_ = true;
    std::vector<int> ids;
    std::vector<std::uint8_t> fl;
    seen_now.clear();
    for (const Nbr& w : nbrs) seen_now.push_back({w.id, w.p});
    same_neighbourhood = pos == pos_prev && seen_now == seen_prev;
    if (same_neighbourhood) {
      for (std::size_t k = 0; k < nbrs.size(); ++k) {
        nbrs[k].half = halves_prev[k];
        ids.push_back(nbrs[k].id);
        fl.push_back(halves_prev[k]);
      }
    }
    memo_next.clear();
    for (Nbr& w : nbrs) {
      if (same_neighbourhood) break;
      std::uint8_t f = 0;
      const EdgeMemo* m = recall(w.id, w.p);
      const bool sight = m ? m->sight : sensor.sight_clear(pos, w.p);
      const bool swept = m ? m->swept : sight && sensor.swept_clear(pos, w.p);
      if (sight) memo_next.push_back({w.id, pos, w.p, sight, swept});
      if (sight) {
        const auto [los, push] = bodies_clear_of_edge(w.p, w.id);
        if (los) {
          f |= kLos;
          if (swept) {
            f |= kClear;
            if (push) f |= kPushOk;
          }
        }
      }
      w.half = f;
      ids.push_back(w.id);
      fl.push_back(f);
    }
    if (!same_neighbourhood) {
      memo.swap(memo_next);
      seen_prev.swap(seen_now);
      pos_prev = pos;
      halves_prev = fl;
    }
    // 16 neighbours per chunk: two ids per double (exact below 2^26 robots), 3 bits each in
    // ids[0] (entries 0-7) and ids[4] (8-15).
    const int total = std::max<int>(1, static_cast<int>((ids.size() + kFlagsPerChunk - 1) / kFlagsPerChunk));
    const std::vector<int> to = ids_of_nbrs();
    for (int c = 0; c < total; ++c) {
      Message m = msg(Stage::Discover, kFlags);
      m.ids[1] = c;
      m.ids[2] = total;
      std::int32_t bits[2] = {0, 0};
      int cnt = 0;
      for (std::size_t k = static_cast<std::size_t>(c) * kFlagsPerChunk; k < ids.size() && cnt < kFlagsPerChunk; ++k, ++cnt) {
        m.values[static_cast<std::size_t>(cnt / 2)] += cnt % 2 == 0 ? ids[k] * kIdShift : ids[k];
        bits[cnt / 8] |= fl[k] << (3 * (cnt % 8));
      }
      m.ids[0] = bits[0];
      m.ids[4] = bits[1];
      m.ids[3] = cnt;
      net.broadcast_to(m, to);
    }
    check_flags_ready();
  }
  std::vector<int> ids_of_nbrs() const {
    std::vector<int> v;
    v.reserve(nbrs.size());
    for (const Nbr& w : nbrs) v.push_back(w.id);
    return v;
  }

  void on_flags(const Message& m) {
    Nbr* w = nbr(m.sender);
    if (w == nullptr) {  // it heard us, we did not hear it
      poison();
      return;
    }
    const bool was_complete = w->chunks_total >= 0 && std::popcount(w->chunks_got) >= w->chunks_total;
    w->chunks_total = m.ids[2];
    w->chunks_got |= std::uint64_t{1} << (m.ids[1] & 63);
    if (!was_complete && std::popcount(w->chunks_got) >= w->chunks_total) ++nbrs_complete;
    // The listed ids ascend (the sender's neighbours in id order): bisect for mine.
    const auto listed = [&m](int k) {
      const double v = m.values[static_cast<std::size_t>(k / 2)];
      const double hi = std::floor(v * (1.0 / kIdShift));
      return static_cast<int>(k % 2 == 0 ? hi : v - hi * kIdShift);
    };
    int lo = 0, hi = m.ids[3];
    while (lo < hi) {
      const int mid = (lo + hi) / 2;
      if (listed(mid) < id) lo = mid + 1;
      else hi = mid;
    }
    if (lo < m.ids[3] && listed(lo) == id) {
      w->lists_me = true;
      w->theirs = static_cast<std::uint8_t>((m.ids[lo / 8 == 0 ? 0 : 4] >> (3 * (lo % 8))) & 7);
    }
    check_flags_ready();
  }

  void check_flags_ready() {
    if (flags_ready || poisoned || !flags_sent_) return;
    if (nbrs_complete < nbrs.size()) return;
    for (const Nbr& w : nbrs)
      if (!w.lists_me) {
        poison();
        return;
      }
    flags_ready = true;
    for (Nbr& w : nbrs) {
      w.flags = w.half & w.theirs;
      comm_ids.push_back(w.id);
      if (w.flags & kLos) sens.push_back(w.id);
      if (w.flags & kClear) graph_nbrs[kMotion].push_back(w.id);
      if (w.flags & kPushOk) graph_nbrs[kPush].push_back(w.id);
      if (w.id > id) {
        if (w.flags & kClear) agg[1] += 1;
        if (w.flags & kPushOk) agg[2] += 1;
      }
    }
    agg[0] = 1;
    sens_disc.assign(sens.size(), -1);
    sens_child.assign(sens.size(), 0);
    build_owned(0);
    agg[3] = owned_fences;
    std::vector<Message> later;
    later.swap(deferred);
    if (id == root) dfs_start();
    for (const Message& m : later) receive(m);
  }

  void poison() {
    poisoned = true;  // never reports up: the root cannot finish, nobody moves this epoch
  }

  // ---------------------------------------------------------------- candidates
  void build_owned(int k) {
    if (owned_built[k]) return;
    owned_built[k] = true;
    if (k == 0 && fences_memo_valid()) {
      owned[0] = memo_fences;
      owned_fences = memo_owned_fences;
      return;
    }
    if (k == 0) build_fences();
    else build_degenerate(D - 1 - k);
    std::sort(owned[k].begin(), owned[k].end(), [](const Cand& a, const Cand& b) { return a.key < b.key; });
    if (k == 0) {
      memo_fences = owned[0];
      memo_owned_fences = owned_fences;
      memo_sens = sens;
      memo_h_gen = h_gen;
      memo_fences_valid = true;
    }
  }
  // My fences and their candidates depend only on where I and the robots I hear stand, on my
  // sensing edges (the filter) and on the heuristic: last epoch's hold when none changed.
  bool fences_memo_valid() const {
    return memo_fences_valid && same_neighbourhood && memo_h_gen == h_gen && memo_sens == sens;
  }

  // What the owner can rule out alone, so that such a candidate never costs a round: the body
  // does not fit, a body it hears is within 2r, one of its own sensing edges passes within r, or
  // (a one-vertex simplex: the owner is the only possible viewer) it cannot see the node. Each is
  // one of the CHECK round's rejections, decided on a subset of the same facts, so the round
  // would reject it too; the centralized planner skips infeasible candidates without counting.
  bool surely_infeasible(const Vec<D>& p, bool sole_viewer) const {
    const double r = def.robot.radius;
    if (!sensor.body_fits(p)) return true;
    if (compare_distance<D>(pos, p, 2 * r) == Sign::Negative) return true;
    for (const Nbr& w : nbrs)
      if (compare_distance<D>(w.p, p, 2 * r) == Sign::Negative) return true;
    for (const int w : sens) {
      const Vec<D>& q = nbr(w)->p;
      if (!surely_far_from_segment<D>(p, pos, q, r) &&
          compare_point_segment_distance<D>(p, pos, q, r) != Sign::Positive)
        return true;
    }
    if (sole_viewer && (!sensor.swept_clear(pos, p) || known_body_near(pos, p, r, false, id, -1)))
      return true;
    return false;
  }

  // Fences whose lowest vertex is me: ridges (me, ...) of my neighbours, apexes = their common
  // neighbours, all of which I know. Same predicates and vertex order as find_fences.
  void build_fences() {
    const double R = def.planner.R, delta = def.planner.delta;
    std::vector<const Nbr*> up;
    for (const Nbr& w : nbrs)
      if (w.id > id) up.push_back(&w);
    const auto add_ridge = [&](const std::array<const Nbr*, D - 1>& others) {
      std::array<Vec<D>, D> v;
      std::array<int, D> sim;
      v[0] = pos;
      sim[0] = id;
      for (int m = 0; m < D - 1; ++m) {
        v[static_cast<std::size_t>(m + 1)] = others[static_cast<std::size_t>(m)]->p;
        sim[static_cast<std::size_t>(m + 1)] = others[static_cast<std::size_t>(m)]->id;
      }
      const std::span<const Vec<D>> fence(v);
      if (!affinely_independent<D>(fence)) return;
      bool ps = false, ng = false;
      for (const Nbr& a : nbrs) {
        bool common = true, in_ridge = false;
        for (const Nbr* o : others) {
          if (o->id == a.id) in_ridge = true;
          else if (!within<D>(a.p, o->p, R)) common = false;
        }
        if (in_ridge || !common) continue;
        const Side s = side_of_fence<D>(fence, a.p);
        ps |= s == Side::Positive;
        ng |= s == Side::Negative;
        if (ps && ng) return;
      }
      ++owned_fences;
      for (const Side side : {Side::Positive, Side::Negative}) {
        if ((side == Side::Positive && ps) || (side == Side::Negative && ng)) continue;
        const VirtualNode<D> vn = virtual_node<D>(fence, side, R, delta);
        if (!vn.ok()) continue;
        if (surely_infeasible(vn.p, false)) continue;
        Cand c;
        c.p = vn.p;
        c.key.key = h->value(vn.p);
        c.key.kind = 0;
        for (int d = 0; d < D; ++d) c.key.simplex[static_cast<std::size_t>(d)] = sim[static_cast<std::size_t>(d)];
        c.key.side = static_cast<std::int8_t>(to_int(side));
        owned[0].push_back(c);
      }
    };
    if constexpr (D == 2) {
      for (const Nbr* a : up) add_ridge({a});
    } else {
      for (std::size_t i = 0; i < up.size(); ++i)
        for (std::size_t j = i + 1; j < up.size(); ++j)
          if (within<D>(up[i]->p, up[j]->p, R)) add_ridge({up[i], up[j]});
    }
  }

  // Degenerate-k candidates of my simplices (me; in 3D also my edges to higher ids), with the
  // planner's four rings (R - delta and half of it, along g and -g; sample offsets 0/100/200/300).
  void build_degenerate(int k) {
    const int kidx = 1 + (D - 2 - k);
    const double R = def.planner.R, delta = def.planner.delta;
    const double half = 0.5 * (R + delta);
    const auto emit = [&](std::span<const int> simplex, std::span<const Vec<D>> pts) {
      Vec<D> c = Vec<D>::Zero();
      for (const Vec<D>& q : pts) c += q;
      const Vec<D> g = h->descent(c / static_cast<double>(pts.size()));
      for (int ring = 0; ring < 4; ++ring) {
        const bool back = ring % 2 == 1;
        if (back && !def.planner.degenerate_both_ways) continue;
        if (ring >= 2 && !def.planner.degenerate_short_ring) continue;
        const double dl = ring >= 2 ? half : delta;
        const Vec<D> gd = back ? Vec<D>(-g) : g;
        std::vector<DegenerateCandidate<D>> found;
        if (pts.size() == 1) {
          found = degenerate_vertex_candidates<D>(pts[0], gd, Vec<D>(pts[0] + gd), R, dl);
        } else if constexpr (D == 3) {
          found = degenerate_edge_candidates(pts[0], pts[1], gd, Vec3(0.5 * (pts[0] + pts[1]) + gd), R, dl);
        }
        for (const auto& dc : found) {
          if (surely_infeasible(dc.p, simplex.size() == 1)) continue;
          Cand cd;
          cd.p = dc.p;
          cd.key.key = h->value(dc.p);
          cd.key.kind = static_cast<std::int8_t>(kidx);
          for (std::size_t m = 0; m < simplex.size(); ++m) cd.key.simplex[m] = simplex[m];
          cd.key.side = 0;
          cd.key.sample = dc.sample + 100 * ring;
          owned[kidx].push_back(cd);
        }
      }
    };
    if (k == 0) {
      const std::array<int, 1> s{id};
      const std::array<Vec<D>, 1> p{pos};
      emit(s, p);
    } else {
      for (const Nbr& w : nbrs) {
        if (w.id < id) continue;
        const std::array<int, 2> s{id, w.id};
        const std::array<Vec<D>, 2> p{pos, w.p};
        emit(s, p);
      }
    }
  }

  // ---------------------------------------------------------------- stage 2: DFS token
  void dfs_start() {
    disc = 0;
    low = 0;
    counter = 1;
    dfs_visited_broadcast();
    dfs_advance();
  }
  void dfs_visited_broadcast() {
    Message m = msg(Stage::Tree, kVisited);
    m.ids[0] = disc;
    if (!sens.empty()) net.broadcast_to(m, sens);
  }
  void dfs_advance() {
    while (next_try < sens.size() && (sens_disc[next_try] >= 0 || sens_child[next_try])) ++next_try;
    if (next_try < sens.size()) {
      trying = sens[next_try];
      trying_disc = counter;
      Message m = msg(Stage::Tree, kToken);
      m.ids[0] = counter;
      m.ids[1] = disc;
      net.send(trying, m);
      return;
    }
    // Finished: back edges lower low; the parent learns low with the token.
    for (std::size_t k = 0; k < sens.size(); ++k)
      if (sens[k] != dfs_parent && !sens_child[k] && sens_disc[k] >= 0) low = std::min(low, sens_disc[k]);
    if (id == root) {
      // The token must have visited the whole roster: a robot that heard nobody (or a team
      // whose discovery lost a link) would otherwise plan for a part of the team.
      if (static_cast<int>(agg[0]) != n) {
        poison();
        return;
      }
      is_cut = dfs_children.size() >= 2;
      motion_edges = static_cast<std::uint64_t>(agg[1]);
      push_edges = static_cast<std::uint64_t>(agg[2]);
      up_parts.assign(dfs_children.size(), {});
      ki = 0;
      next_query();
      return;
    }
    Message m = msg(Stage::Tree, kReturn);
    m.ids[0] = counter;
    m.ids[1] = low;
    for (int k = 0; k < 4; ++k) m.values[static_cast<std::size_t>(k)] = agg[k];
    net.send(dfs_parent, m);
    up_parts.assign(dfs_children.size(), {});
  }
  void on_token(const Message& m) {
    if (disc >= 0) {
      Message b = msg(Stage::Tree, kBounce);
      b.ids[0] = disc;
      net.send(m.sender, b);
      return;
    }
    const int k = index_of(sens, m.sender);
    if (k < 0) {  // not a sensing neighbour of ours: the views disagree
      poison();
      return;
    }
    disc = m.ids[0];
    low = disc;
    counter = disc + 1;
    dfs_parent = m.sender;
    sens_disc[static_cast<std::size_t>(k)] = m.ids[1];
    dfs_visited_broadcast();
    dfs_advance();
  }
  void on_visited(const Message& m) {
    const int k = index_of(sens, m.sender);
    if (k >= 0 && !sens_child[static_cast<std::size_t>(k)]) sens_disc[static_cast<std::size_t>(k)] = m.ids[0];
  }
  void on_bounce(const Message& m) {
    if (m.sender != trying) return;
    const int k = index_of(sens, m.sender);
    sens_disc[static_cast<std::size_t>(k)] = m.ids[0];
    trying = -1;
    dfs_advance();
  }
  void on_return(const Message& m) {
    if (m.sender != trying) return;
    const int k = index_of(sens, m.sender);
    sens_child[static_cast<std::size_t>(k)] = 1;
    sens_disc[static_cast<std::size_t>(k)] = trying_disc;
    dfs_children.push_back(m.sender);
    counter = m.ids[0];
    const int lc = m.ids[1];
    low = std::min(low, lc);
    if (id != root && lc >= disc) is_cut = true;
    for (int q = 0; q < 4; ++q) agg[q] += m.values[static_cast<std::size_t>(q)];
    trying = -1;
    dfs_advance();
  }

  // ---------------------------------------------------------------- rounds
  // Candidate payload: doubles (key, p, vertices) over ceil(len / 8) parts; ints = simplex.
  static std::vector<double> cand_doubles(const CandidateKey& k, const Vec<D>& p, int nv,
                                          const std::array<Vec<D>, 3>& verts) {
    std::vector<double> v;
    v.push_back(k.key);
    for (int d = 0; d < D; ++d) v.push_back(p[d]);
    for (int q = 0; q < nv; ++q)
      for (int d = 0; d < D; ++d) v.push_back(verts[static_cast<std::size_t>(q)][d]);
    return v;
  }
  static int simplex_size(const CandidateKey& k) {
    int c = 0;
    for (const int s : k.simplex) c += s >= 0;
    return c;
  }
  static int parts_for(const CandidateKey& k, bool has) {
    if (!has) return 1;
    const int len = 1 + D + D * simplex_size(k);
    return (len + 7) / 8;
  }
  std::vector<Message> cand_messages(Stage st, Mt t, int rk, bool has, const CandidateKey& k,
                                     const Vec<D>& p, int nv, const std::array<Vec<D>, 3>& verts) const {
    std::vector<Message> out;
    const std::vector<double> v = has ? cand_doubles(k, p, nv, verts) : std::vector<double>{};
    const int parts = parts_for(k, has);
    for (int q = 0; q < parts; ++q) {
      Message m = msg(st, t);
      m.ids[4] = round;
      m.ids[3] = pack(rk, q, k, has);
      for (int s = 0; s < 3; ++s) m.ids[static_cast<std::size_t>(s)] = k.simplex[static_cast<std::size_t>(s)];
      for (std::size_t i = 0; i < 8 && q * 8 + i < v.size(); ++i) m.values[i] = v[q * 8 + i];
      out.push_back(m);
    }
    return out;
  }
  static void parse_cand(std::span<const Message> parts, CandidateKey& k, Vec<D>& p, int& nv,
                         std::array<Vec<D>, 3>& verts) {
    const Message& m0 = parts[0];
    for (int s = 0; s < 3; ++s) k.simplex[static_cast<std::size_t>(s)] = m0.ids[static_cast<std::size_t>(s)];
    unpack_key(m0.ids[3], k);
    std::vector<double> v(parts.size() * 8);
    for (const Message& m : parts)
      for (std::size_t i = 0; i < 8; ++i) v[static_cast<std::size_t>(part_of(m.ids[3])) * 8 + i] = m.values[i];
    k.key = v[0];
    for (int d = 0; d < D; ++d) p[d] = v[static_cast<std::size_t>(1 + d)];
    nv = simplex_size(k);
    for (int q = 0; q < nv; ++q)
      for (int d = 0; d < D; ++d) verts[static_cast<std::size_t>(q)][d] = v[static_cast<std::size_t>(1 + D + q * D + d)];
  }

  Stage round_stage(int rk) const {
    if (rk == kQuery || rk == kCheck || rk == kFlood) return cand_stage();
    if (rk == kDecide) return Stage::Path;
    return Stage::Tail;
  }

  // Root: start a round by "receiving" its own DOWN.
  void root_round(int rk, std::vector<Message> parts) {
    const int next = round + 1;
    for (Message& m : parts) {
      m.ids[4] = next;
      m.ids[3] = (m.ids[3] & ~15) | rk;
      m.stage = static_cast<std::uint8_t>(round_stage(rk));
      m.sender = id;
      on_down(m);
    }
  }
  Message down_msg(int rk) const {
    Message m = msg(round_stage(rk), kDown);
    m.ids[3] = rk;
    return m;
  }

  void on_down(const Message& m) {
    const int rnd = m.ids[4];
    if (rnd < round) return;  // an old round
    if (rnd > round) {
      round = rnd;
      round_kind = rk_of(m.ids[3]);
      down_parts.clear();
      down_expected = round_kind == kCheck ? parts_for_msg(m) : 1;
      round_started = false;
    }
    if (round_started) return;
    for (const Message& q : down_parts)
      if (part_of(q.ids[3]) == part_of(m.ids[3])) return;
    down_parts.push_back(m);
    for (const int c : dfs_children) net.send(c, m);
    if (static_cast<int>(down_parts.size()) < down_expected) return;
    std::sort(down_parts.begin(), down_parts.end(),
              [](const Message& a, const Message& b) { return part_of(a.ids[3]) < part_of(b.ids[3]); });
    round_started = true;
    start_round();
  }
  bool round_started = false;
  static int parts_for_msg(const Message& m) {
    CandidateKey k;
    for (int s = 0; s < 3; ++s) k.simplex[static_cast<std::size_t>(s)] = m.ids[static_cast<std::size_t>(s)];
    return parts_for(k, has_of(m.ids[3]));
  }

  void start_round() {
    ups_pending = static_cast<int>(dfs_children.size());
    for (auto& p : up_parts) p.clear();
    own_ready = false;
    up_sent = false;
    const Message& m = down_parts[0];
    switch (round_kind) {
      case kFlood:
      case kQuery: {
        q_best.reset();
        const int k = m.ids[0];
        ki = k;
        build_owned(k);
        const bool hl = m.ids[1] != 0;
        CandidateKey lk;
        lk.key = m.values[0];
        lk.kind = static_cast<std::int8_t>(m.values[1]);
        lk.side = static_cast<std::int8_t>(m.values[2]);
        lk.sample = static_cast<int>(m.values[3]);
        lk.simplex = {static_cast<int>(m.values[4]), static_cast<int>(m.values[5]), static_cast<int>(m.values[6])};
        const bool exact = m.ids[2] != 0;  // fetch the flood's winner from its owner
        for (const Cand& c : owned[k])
          if (exact ? c.key == lk : (!hl || lk < c.key)) {
            q_best = c;
            break;
          }
        q_nv = 0;
        if (q_best) {
          q_nv = simplex_size(q_best->key);
          for (int v = 0; v < q_nv; ++v) q_verts[static_cast<std::size_t>(v)] = vertex_pos(q_best->key.simplex[static_cast<std::size_t>(v)]);
        }
        if (rk_of(m.ids[3]) == kFlood) {
          cons_start();
          break;
        }
        own_ready = true;
        break;
      }
      case kCheck:
        cur = Current{};
        parse_cand(down_parts, cur.key, cur.p, cur.nv, cur.verts);
        cur.serial = round;
        for (Bfs& b : bfs) b = Bfs{};
        for (Tree& t : tree) t = Tree{};
        for (auto& pp : pending_parent) pp.clear();
        for (int g = 0; g < 2; ++g) bfs[g].nd.assign(graph_nbrs[g].size(), kInf);
        flood_sent = flood_recv = 0;
        for (int& l : slot_labels) l = -1;
        check_bits = witness();
        if (bridging && my_slot() >= 0) slot_labels[my_slot()] = mlabel;
        own_ready = true;
        break;
      case kBfs: {  // starts the hop-tree flood at the viewers; also its first wave
        const int g = m.ids[0];
        round_graph = g;
        viewers = m.ids[1];
        head_block = m.ids[2] & 7;
        anchors = (m.ids[2] >> 4) & 7;
        const int slot = my_slot();
        if (slot >= 0 && (viewers >> slot & 1)) bfs_start_root(g);
        start_wave();
        break;
      }
      case kWave:
        start_wave();
        break;
      case kTreeRound:
        round_graph = m.ids[0];
        bridging = m.ids[1] != 0;
        t_best.reset();
        t_count = 0;
        tree_start(round_graph);
        break;
      case kCap:
        round_graph = m.ids[0];
        bridging = m.values[1] != 0;
        cap_key = LeafKey{m.ids[1], m.values[0], m.ids[2], bridging};
        cap_count = 0;
        {
          const Tree& t = tree[round_graph];
          const Bfs& b = bfs[round_graph];
          if (t.active && t.leaf_known && t.children == 0 && tail_candidate() &&
              LeafKey{b.depth, hv, id, bridging}.before(cap_key))
            cap_count = 1;
        }
        own_ready = true;
        break;
      case kDecide:
        own_ready = true;
        if (m.ids[0] == 1 && m.ids[1] == id) start_path(m.ids[2]);
        break;
      case kLabel:
        bridging = true;
        label_start();
        break;
      case kCount:
        mlabel = bfs[kLabels].depth;  // the flood has ended: final
        count_acc = mlabel == id ? 1 : 0;
        own_ready = true;
        break;
    }
    maybe_up();
  }

  Vec<D> vertex_pos(int v) const {
    if (v == id) return pos;
    const Nbr* w = nbr(v);
    RIPSNAV_ASSERT(w != nullptr, "simplex vertex is a neighbour of its owner");
    return w->p;
  }
  int my_slot() const {
    for (int s = 0; s < cur.nv; ++s)
      if (cur.key.simplex[static_cast<std::size_t>(s)] == id) return s;
    return -1;
  }
  bool progress_noncut() const { return !is_cut && hv > cur.key.key + def.planner.eta; }
  // A leaf the tail search examines: progressing and not a cut vertex; in the bridge pass any
  // leaf that is not a cut vertex.
  bool tail_candidate() const { return bridging ? !is_cut : progress_noncut(); }

  // What this robot witnesses about the candidate: its own body, its own sensing edges, its own
  // sight to the node when it is a vertex, and whether it anchors the node.
  int witness() const {
    const double r = def.robot.radius, R = def.planner.R;
    const Vec<D>& p = cur.p;
    int bits = 0;
    const int slot = my_slot();
    if (slot == 0 && !sensor.body_fits(p)) bits |= kObstacle;
    if (compare_distance<D>(pos, p, 2 * r) == Sign::Negative) bits |= kOverlap;
    for (const int w : sens) {
      if (w < id) continue;
      const Vec<D>& q = nbr(w)->p;
      if (!surely_far_from_segment<D>(p, pos, q, r) &&
          compare_point_segment_distance<D>(p, pos, q, r) != Sign::Positive)
        bits |= kCuts;
    }
    if (slot >= 0 && sensor.swept_clear(pos, p) && !known_body_near(pos, p, r, false, id, -1))
      bits |= 1 << (kViewerShift + slot);
    for (int s = 0; s < cur.nv; ++s) {
      const int v = cur.key.simplex[static_cast<std::size_t>(s)];
      if (v == id) continue;
      if (compare_point_segment_distance<D>(pos, cur.verts[static_cast<std::size_t>(s)], p, 2 * r) == Sign::Negative)
        bits |= 1 << (kHeadShift + s);
      if (within<D>(p, pos, R - r) && sensor.sight_clear(p, pos) && !known_body_near(p, pos, r, false, id, v))
        bits |= 1 << (kAnchorShift + s);
    }
    return bits;
  }

  void on_up(const Message& m) {
    if (m.ids[4] != round || up_sent) return;
    auto it = std::find(dfs_children.begin(), dfs_children.end(), m.sender);
    if (it == dfs_children.end()) return;
    auto& parts = up_parts[static_cast<std::size_t>(it - dfs_children.begin())];
    for (const Message& q : parts)
      if (part_of(q.ids[3]) == part_of(m.ids[3])) return;
    parts.push_back(m);
    const int need = round_kind == kQuery ? parts_for_msg(m) : 1;
    if (static_cast<int>(parts.size()) < need) return;
    std::sort(parts.begin(), parts.end(), [](const Message& a, const Message& b) { return part_of(a.ids[3]) < part_of(b.ids[3]); });
    combine(parts);
    --ups_pending;
    maybe_up();
  }

  void combine(std::span<const Message> parts) {
    const Message& m = parts[0];
    switch (round_kind) {
      case kQuery:
        if (has_of(m.ids[3])) {
          Cand c;
          int nv = 0;
          std::array<Vec<D>, 3> verts{};
          parse_cand(parts, c.key, c.p, nv, verts);
          if (!q_best || c.key < q_best->key) {
            q_best = c;
            q_nv = nv;
            q_verts = verts;
          }
        }
        break;
      case kCheck:
        check_bits |= m.ids[0];
        for (int q = 0; q < 3; ++q) slot_labels[q] = std::max(slot_labels[q], m.ids[static_cast<std::size_t>(1 + q)]);
        break;
      case kCount: count_acc += m.ids[0]; break;
      case kBfs:
      case kWave:
        bfs_capable = bfs_capable || m.ids[0] != 0;
        acc_pending += m.ids[1];
        acc_sent += m.values[1];
        acc_recv += m.values[2];
        break;
      case kTreeRound:
        t_count += m.ids[2];
        if (m.ids[0] > 0) {
          const LeafKey k{m.ids[0], m.values[0], m.ids[1], bridging};
          if (!t_best || k.before(*t_best)) t_best = k;
        }
        break;
      case kCap: cap_count += m.ids[0]; break;
      default: break;
    }
  }

  void maybe_up() {
    if (up_sent || poisoned || !own_ready || ups_pending > 0) return;
    up_sent = true;
    if (id == root) {
      round_done();
      return;
    }
    std::vector<Message> out;
    if (round_kind == kQuery) {
      const CandidateKey k = q_best ? q_best->key : CandidateKey{};
      out = cand_messages(round_stage(kQuery), kUp, kQuery, q_best.has_value(), k,
                          q_best ? q_best->p : Vec<D>::Zero(), q_nv, q_verts);
    } else {
      Message m = msg(round_stage(round_kind), kUp);
      m.ids[4] = round;
      m.ids[3] = round_kind;
      switch (round_kind) {
        case kCheck:
          m.ids[0] = check_bits;
          for (int q = 0; q < 3; ++q) m.ids[static_cast<std::size_t>(1 + q)] = slot_labels[q];
          break;
        case kCount: m.ids[0] = count_acc; break;
        case kBfs:
        case kWave:
          add_own_wave();
          m.ids[0] = bfs_capable ? 1 : 0;
          m.ids[1] = acc_pending;
          m.values[1] = acc_sent;
          m.values[2] = acc_recv;
          break;
        case kTreeRound:
          m.ids[2] = t_count;
          if (t_best) {
            m.ids[0] = t_best->depth;
            m.ids[1] = t_best->id;
            m.values[0] = t_best->h;
          }
          break;
        case kCap: m.ids[0] = cap_count; break;
        default: break;
      }
      out.push_back(m);
    }
    for (const Message& m : out) net.send(dfs_parent, m);
  }

  // ---------------------------------------------------------------- root controller
  void next_query() {
    if (ki >= D) {
      // Would-be fixed point: the bridge pass (planner.cpp) when the motion-clear graph has
      // several components; first label them (least id), then count them.
      if (!bridging && def.planner.bridge_components && def.planner.tail == TailRule::Deepest) {
        root_round(kLabel, {down_msg(kLabel)});
        return;
      }
      decide_fixed();
      return;
    }
    if (searched >= def.planner.max_candidates) {
      next_kind();
      return;
    }
    Message m = down_msg(kQuery);
    m.ids[0] = ki;
    m.ids[1] = has_last ? 1 : 0;
    m.values[0] = last.key;
    m.values[1] = last.kind;
    m.values[2] = last.side;
    m.values[3] = last.sample;
    for (int s = 0; s < 3; ++s) m.values[static_cast<std::size_t>(4 + s)] = last.simplex[static_cast<std::size_t>(s)];
    root_round(def.consensus == Consensus::Flood ? kFlood : kQuery, {m});
  }
  void next_kind() {
    ++ki;
    has_last = false;
    searched = 0;
    next_query();
  }
  void reject_current() {
    has_last = true;
    last = cur.key;
    next_query();
  }
  void round_done() {
    switch (round_kind) {
      case kLabel:
        root_round(kCount, {down_msg(kCount)});
        return;
      case kCount:
        if (count_acc <= 1) {
          decide_fixed();
          return;
        }
        ki = 0;  // the bridge pass: every kind again, its own candidate cap
        has_last = false;
        searched = 0;
        next_query();
        return;
      case kFlood: {
        if (!cons.has) {
          next_kind();
          return;
        }
        // The flood agreed on a key; its owner alone knows the node and the vertices.
        Message m = down_msg(kQuery);
        m.ids[0] = ki;
        m.ids[1] = 1;
        m.ids[2] = 1;
        put_key(m, cons.key);
        root_round(kQuery, {m});
        return;
      }
      case kQuery: {
        if (!q_best) {
          next_kind();
          return;
        }
        ++examined;
        std::vector<Message> parts = cand_messages(cand_stage(), kDown, kCheck, true, q_best->key,
                                                   q_best->p, q_nv, q_verts);
        root_round(kCheck, parts);
        return;
      }
      case kCheck: {
        const int vmask = (check_bits >> kViewerShift) & 7;
        if ((check_bits & (kObstacle | kOverlap | kCuts)) != 0 || vmask == 0) {
          reject_current();
          return;
        }
        viewers = vmask;
        head_block = (check_bits >> kHeadShift) & 7;
        anchors = (check_bits >> kAnchorShift) & 7;
        if (bridging) {
          // Only candidates whose viewers lie in two or more motion components, and only those
          // count against the cap.
          int first = -1;
          bool spans = false;
          for (int q = 0; q < 3; ++q) {
            if (!(viewers >> q & 1)) continue;
            if (first < 0) first = slot_labels[q];
            else spans = spans || slot_labels[q] != first;
          }
          if (!spans) {
            reject_current();
            return;
          }
          ++searched;
        }
        bfs_round(kMotion);
        return;
      }
      case kBfs:
      case kWave:
        add_own_wave();
        if (!flood_terminated()) {
          if (++waves > kMaxWaves) {  // a message lost for good (the link layer gave up)
            poison();
            return;
          }
          root_round(kWave, {down_msg(kWave)});
          return;
        }
        flood_done();
        return;
      case kTreeRound: {
        if (t_best && t_count > def.planner.max_leaves) {
          Message m = down_msg(kCap);
          m.ids[0] = round_graph;
          m.ids[1] = t_best->depth;
          m.ids[2] = t_best->id;
          m.values[0] = t_best->h;
          m.values[1] = bridging ? 1 : 0;
          root_round(kCap, {m});
          return;
        }
        tree_result(t_best.has_value());
        return;
      }
      case kCap:
        tree_result(cap_count < def.planner.max_leaves);
        return;
      case kDecide: return;
    }
  }
  // ---------------------------------------------------------------- flooding consensus
  // The thesis's Alg. 2 scheme, kept for reproduction: every robot floods its least candidate
  // key over the sensing graph and re-sends on every improvement; instead of the thesis's time
  // limit, Dijkstra-Scholten acknowledgments tell the root (the initiator) that the flood has
  // ended, when every robot holds the team's least key. Decisions equal the tree scheme's.
  static void put_key(Message& m, const CandidateKey& k) {
    m.values[0] = k.key;
    m.values[1] = k.kind;
    m.values[2] = k.side;
    m.values[3] = k.sample;
    for (int s = 0; s < 3; ++s) m.values[static_cast<std::size_t>(4 + s)] = k.simplex[static_cast<std::size_t>(s)];
  }
  static CandidateKey get_key(const Message& m) {
    CandidateKey k;
    k.key = m.values[0];
    k.kind = static_cast<std::int8_t>(m.values[1]);
    k.side = static_cast<std::int8_t>(m.values[2]);
    k.sample = static_cast<int>(m.values[3]);
    for (int s = 0; s < 3; ++s) k.simplex[static_cast<std::size_t>(s)] = static_cast<int>(m.values[static_cast<std::size_t>(4 + s)]);
    return k;
  }
  void cons_start() {
    cons = Cons{};
    cons.has = q_best.has_value();
    if (q_best) cons.key = q_best->key;
    ups_pending = 0;  // no convergecast: the root learns the end from the acknowledgments
    if (id != root) up_sent = true;
    if (id == root) {
      cons.ds_parent = -1;
      cons_send();
      cons_try_finish();
    }
    std::vector<Message> early;
    early.swap(cons_early);
    for (const Message& e : early) on_cons(e);
  }
  void cons_send() {
    Message m = msg(cand_stage(), kCons);
    m.ids[0] = cons.has ? 1 : 0;
    m.ids[3] = kFlood;
    m.ids[4] = round;
    put_key(m, cons.key);
    cons.sent = true;
    cons.deficit += static_cast<int>(sens.size());
    if (!sens.empty()) net.broadcast_to(m, sens);
  }
  void on_cons(const Message& m) {
    if (index_of(sens, m.sender) < 0) return;  // heard in range, not a sensing neighbour
    const int rnd = m.ids[4];
    if (rnd > round || (rnd == round && !round_started)) {
      cons_early.push_back(m);
      return;
    }
    if (rnd < round || round_kind != kFlood) return;
    bool improved = false;
    if (m.ids[0] != 0) {
      const CandidateKey k = get_key(m);
      if (!cons.has || k < cons.key) {
        cons.has = true;
        cons.key = k;
        improved = true;
      }
    }
    const bool idle = cons.ds_parent == -2;
    if (improved || !cons.sent) cons_send();
    if (idle) {
      cons.ds_parent = m.sender;
    } else {
      Message a = msg(cand_stage(), kConsAck);
      a.ids[4] = round;
      net.send(m.sender, a);
    }
    cons_try_finish();
  }
  void on_cons_ack(const Message& m) {
    if (m.ids[4] != round || round_kind != kFlood) return;
    --cons.deficit;
    cons_try_finish();
  }
  void cons_try_finish() {
    if (cons.ds_parent == -2 || cons.deficit > 0) return;
    const int parent = cons.ds_parent;
    cons.ds_parent = -2;
    if (parent == -1) {
      own_ready = true;
      maybe_up();
      return;
    }
    Message a = msg(cand_stage(), kConsAck);
    a.ids[4] = round;
    net.send(parent, a);
  }

  // Mattern's counting waves on the aggregation tree: the flood has ended when two consecutive
  // waves see no pending send and the same totals, sent = received. (A robot sends only at the
  // start or after receiving, so no message can hide between two such waves.) This costs two
  // messages per robot per wave instead of an acknowledgment per DEPTH link.
  bool flood_terminated() {
    const bool done = round_kind == kWave && acc_pending == 0 && wave_pending == 0 &&
                      acc_sent == acc_recv && acc_sent == wave_sent && acc_recv == wave_recv;
    if (round_kind == kBfs) waves = 0;
    wave_sent = acc_sent;
    wave_recv = acc_recv;
    wave_pending = acc_pending;
    return done;
  }
  // The robot's own counters join its subtree's sums once, as its wave reply leaves.
  void add_own_wave() {
    acc_sent += flood_sent;
    acc_recv += flood_recv;
    acc_pending += bfs[kMotion].send_pending ? 1 : 0;
    bfs_capable = bfs_capable || capable_here(kMotion);
  }
  void start_wave() {
    bfs_capable = false;
    acc_sent = acc_recv = 0;
    acc_pending = 0;
    own_ready = true;
  }
  // One flood gave both graphs' depths (push-clear edges are motion-clear).
  void flood_done() {
    if (bridging) {  // motion-clear trees only, no progress test
      graphs_left = {kMotion};
      tree_round(kMotion);
      return;
    }
    if (!bfs_capable) {  // no tail can progress in the viewers' motion components
      reject_current();
      return;
    }
    ++searched;
    if (push_edges == motion_edges) graphs_left = {kMotion};
    else graphs_left = {kPush, kMotion};
    tree_round(graphs_left.front());
  }
  void bfs_round(int g) {
    Message m = down_msg(kBfs);
    m.ids[0] = g;
    m.ids[1] = viewers;
    m.ids[2] = head_block | (anchors << 4);
    root_round(kBfs, {m});
  }
  void tree_round(int g) {
    Message m = down_msg(kTreeRound);
    m.ids[0] = g;
    m.ids[1] = bridging ? 1 : 0;
    root_round(kTreeRound, {m});
  }
  void tree_result(bool found) {
    const int g = round_graph;
    if (found) {
      decide_tail(t_best->id, g);
      return;
    }
    graphs_left.erase(graphs_left.begin());
    if (!graphs_left.empty()) {
      tree_round(graphs_left.front());
      return;
    }
    reject_current();
  }
  void decide_tail(int tail, int g) {
    std::vector<int> vs;
    for (int s = 0; s < cur.nv; ++s)
      if (viewers >> s & 1) vs.push_back(cur.key.simplex[static_cast<std::size_t>(s)]);
    act.decided(epoch, tail, cur.key, cur.p, vs, examined, bridging);
    Message m = down_msg(kDecide);
    m.ids[0] = 1;
    m.ids[1] = tail;
    m.ids[2] = g;
    root_round(kDecide, {m});
  }
  void decide_fixed() {
    act.decided(epoch, -1, CandidateKey{}, Vec<D>::Zero(), {}, examined, false);
    Message m = down_msg(kDecide);
    m.ids[0] = 0;
    root_round(kDecide, {m});
  }

  // ---------------------------------------------------------------- stage 4: hop trees
  // The hop-tree flood is one diffusing computation for both graphs (g = kMotion): a DEPTH
  // message carries the sender's motion depth (ids[0]) and push depth (ids[1]); push depths only
  // travel along push-clear edges, which are all motion-clear. The label flood is g = kLabels.
  void bfs_send(int g) {
    Bfs& b = bfs[g];
    Message m = msg(Stage::Tail, kDepth);
    m.ids[0] = b.depth;
    m.ids[1] = g == kMotion ? bfs[kPush].depth : kInf;
    m.ids[3] = g;
    m.ids[4] = cur.serial;
    const auto& gn = flood_nbrs(g);
    if (g == kLabels) b.deficit += static_cast<int>(gn.size());
    else flood_sent += static_cast<double>(gn.size());
    if (!gn.empty()) net.broadcast_to(m, gn);
  }
  // An improvement is sent after flood_hold_ms, with whatever improved meanwhile: with random
  // latencies a robot's depth often improves several times within one latency, and every
  // DEPTH costs a message per neighbour plus their acknowledgments. The values and the
  // termination do not depend on the hold (a robot with a send pending stays engaged).
  void bfs_changed(int g) {
    Bfs& b = bfs[g];
    if (def.flood_hold_ms <= 0) {
      bfs_send(g);
      return;
    }
    if (b.send_pending) return;
    b.send_pending = true;
    const int gen = ++b.send_gen;
    const std::uint64_t e = epoch;
    const int serial = cur.serial;
    net.call_at(net.now() + def.flood_hold_ms, [this, e, serial, g, gen] {
      Bfs& c = bfs[g];
      if (epoch != e || cur.serial != serial || !c.send_pending || c.send_gen != gen || poisoned) return;
      c.send_pending = false;
      bfs_send(g);
      bfs_try_finish(g);
    });
  }
  const std::vector<int>& flood_nbrs(int g) const { return graph_nbrs[g == kLabels ? kMotion : g]; }
  // Every robot starts the label flood as its own root with its id.
  // (A neighbour's flood may have engaged us already: then our start is part of its computation.)
  void label_start() {
    Bfs& b = bfs[kLabels];
    const bool was_idle = b.ds_parent == -2;
    if (id < b.depth) {
      b.depth = id;
      bfs_changed(kLabels);
    }
    if (was_idle) b.ds_parent = -1;
    else b.root_done = true;
    bfs_try_finish(kLabels);
    if (b.root_done) own_ready = true;
  }
  bool capable_here(int g) const { return g == kMotion && bfs[g].depth != kInf && progress_noncut(); }
  // A viewer: depth 1 in both graphs (final at once, so sent without a hold).
  void bfs_start_root(int g) {
    Bfs& b = bfs[g];
    if (1 < b.depth || 1 < bfs[kPush].depth) {
      b.depth = 1;
      bfs[kPush].depth = 1;
      b.send_pending = false;
      bfs_send(g);
    }
  }
  // Dijkstra-Scholten termination of the label flood (g = kLabels).
  void bfs_try_finish(int g) {
    Bfs& b = bfs[g];
    if (g != kLabels) return;
    if (b.ds_parent == -2 || b.deficit > 0 || b.send_pending) return;
    b.capable = b.capable || capable_here(g);
    const int parent = b.ds_parent;
    b.ds_parent = -2;
    if (parent == -1) {
      b.root_done = true;
      if (round_kind == kLabel && !own_ready) {
        own_ready = true;
        maybe_up();
      }
      return;
    }
    Message a = msg(Stage::Tail, kDsAck);
    a.ids[0] = b.capable ? 1 : 0;
    a.ids[3] = g;
    a.ids[4] = cur.serial;
    net.send(parent, a);
  }
  // Lowers depth to offer + 1 (hop depths) and nd to offer; true if depth improved.
  static bool offer_depth(Bfs& b, std::size_t k, int offer) {
    if (offer == kInf) return false;
    b.nd[k] = std::min(b.nd[k], offer);
    if (offer + 1 >= b.depth) return false;
    b.depth = offer + 1;
    return true;
  }
  void on_depth(const Message& m) {
    if (m.ids[4] != cur.serial) return;
    const int g = m.ids[3];
    const int k = index_of(flood_nbrs(g), m.sender);
    if (k < 0) return;  // not an edge of this graph
    Bfs& b = bfs[g];
    bool improved = false;
    if (g == kLabels) {  // labels travel unchanged (least id wins)
      if (m.ids[0] < b.depth) {
        b.depth = m.ids[0];
        improved = true;
      }
    } else {
      improved = offer_depth(b, static_cast<std::size_t>(k), m.ids[0]);
      const int kp = index_of(graph_nbrs[kPush], m.sender);
      if (kp >= 0) improved = offer_depth(bfs[kPush], static_cast<std::size_t>(kp), m.ids[1]) || improved;
    }
    if (g != kLabels) {
      flood_recv += 1;
      if (improved) bfs_changed(g);
      return;
    }
    const bool idle = b.ds_parent == -2;
    if (improved) bfs_changed(g);
    if (idle) {
      b.ds_parent = m.sender;
    } else {
      Message a = msg(Stage::Tail, kDsAck);
      a.ids[3] = g;
      a.ids[4] = cur.serial;
      net.send(m.sender, a);
    }
    bfs_try_finish(g);
  }
  void on_dsack(const Message& m) {
    if (m.ids[4] != cur.serial) return;
    const int g = m.ids[3];
    Bfs& b = bfs[g];
    --b.deficit;
    b.capable = b.capable || m.ids[0] != 0;
    bfs_try_finish(g);
  }

  // Parents once depths are final: the centralized tie-break (heuristic value, id) among the
  // neighbours one level up, not the first message to arrive (thesis Alg. 3's bug).
  void tree_start(int g) {
    Tree& t = tree[g];
    const Bfs& b = bfs[g];
    if (b.depth == kInf) {
      own_ready = true;
      return;
    }
    t.active = true;
    const auto& gn = graph_nbrs[g];
    std::vector<int>& up = scratch_ids;  // neighbours one level up: they wait for my PARENT
    up.clear();
    for (std::size_t k = 0; k < gn.size(); ++k) {
      const int d = b.nd[k];
      if (d == b.depth + 1) ++t.expect;
      if (b.depth >= 2 && d == b.depth - 1) {
        up.push_back(gn[k]);
        const Nbr* w = nbr(gn[k]);
        if (t.parent < 0) t.parent = w->id;
        else {
          const Nbr* p = nbr(t.parent);
          if (w->h < p->h || (w->h == p->h && w->id < p->id)) t.parent = w->id;
        }
      }
    }
    if (b.depth >= 2) {
      Message m = msg(Stage::Tail, kParent);
      m.ids[0] = t.parent;
      m.ids[1] = b.depth;
      m.ids[3] = g;
      m.ids[4] = cur.serial;
      net.broadcast_to(m, up);
    } else {
      const int slot = my_slot();
      t.path_ok = !(head_block >> slot & 1);
    }
    for (const auto& [from, ok] : t.early_pathok) on_pathok_from(g, from, ok);
    t.early_pathok.clear();
    // PARENT messages that arrived before this round started were counted in pending_parent_.
    for (const auto& pm : pending_parent[g]) apply_parent(g, pm.first, pm.second);
    pending_parent[g].clear();
    tree_progress(g);
  }
  std::vector<std::pair<int, int>> pending_parent[2];  // (sender, its parent) before tree_start
  std::vector<int> scratch_ids;

  void on_parent(const Message& m) {
    if (m.ids[4] != cur.serial) return;
    const int g = m.ids[3];
    if (index_of(graph_nbrs[g], m.sender) < 0) return;
    if (!tree[g].active) {
      pending_parent[g].push_back({m.sender, m.ids[0]});
      return;
    }
    apply_parent(g, m.sender, m.ids[0]);
    tree_progress(g);
  }
  void apply_parent(int g, int sender, int parent) {
    Tree& t = tree[g];
    const int k = index_of(graph_nbrs[g], sender);
    if (bfs[g].nd[static_cast<std::size_t>(k)] != bfs[g].depth + 1) return;
    ++t.heard;
    if (parent == id) {
      ++t.children;
      t.child_ids.push_back(sender);
    }
  }
  void on_pathok(const Message& m) {
    if (m.ids[4] != cur.serial) return;
    const int g = m.ids[3];
    Tree& t = tree[g];
    if (!t.active) {
      t.early_pathok.push_back({m.sender, m.ids[0] != 0});
      return;
    }
    on_pathok_from(g, m.sender, m.ids[0] != 0);
    tree_progress(g);
  }
  void on_pathok_from(int g, int from, bool ok) {
    Tree& t = tree[g];
    if (from != t.parent || t.path_ok) return;
    const Nbr* p = nbr(t.parent);
    const double r2 = 2 * def.robot.radius;
    const bool edge = (p->flags & kPushOk) != 0 &&
                      compare_point_segment_distance<D>(cur.p, pos, p->p, r2) != Sign::Negative;
    t.path_ok = ok && edge;
  }
  // The path's clearance is the AND of every move's: a move from me to my parent's position
  // must keep 2r from every body but mine and my parent's at their start positions (those that
  // moved before me stand where the next one started) and from the frontier body.
  void tree_progress(int g) {
    Tree& t = tree[g];
    if (!t.active) return;
    if (!t.leaf_known && t.heard >= t.expect) {
      t.leaf_known = true;
      std::sort(t.child_ids.begin(), t.child_ids.end());
    }
    if (t.leaf_known && t.children > 0 && t.path_ok && !t.pathok_sent) {
      t.pathok_sent = true;
      Message m = msg(Stage::Tail, kPathOk);
      m.ids[0] = *t.path_ok ? 1 : 0;
      m.ids[3] = g;
      m.ids[4] = cur.serial;
      net.broadcast_to(m, t.child_ids);
    }
    if (round_kind != kTreeRound || round_graph != g || own_ready || !t.leaf_known) return;
    if (t.children == 0 && tail_candidate()) {
      if (!t.path_ok) return;  // wait for the path's clearance
      ++t_count;
      const int slot = my_slot();
      const bool alone = bfs[g].depth == 1;
      const bool anchored = !alone || (viewers & ~(1 << slot)) != 0 || (anchors >> slot & 1);
      if (*t.path_ok && anchored) {
        const LeafKey k{bfs[g].depth, hv, id, bridging};
        if (!t_best || k.before(*t_best)) t_best = k;
      }
    }
    own_ready = true;
    maybe_up();
  }

  // ---------------------------------------------------------------- stage 5: path and commit
  Move<D> my_move(int g) const {
    Move<D> mv;
    mv.robot = id;
    mv.from = pos;
    mv.to = bfs[g].depth == 1 ? cur.p : nbr(tree[g].parent)->p;
    return mv;
  }
  void start_path(int g) {
    path_graph = g;
    path_child = -1;
    if (bfs[g].depth == 1) {  // tail = head
      commit(g);
      act.start_push(id, epoch);
      return;
    }
    Message m = msg(Stage::Path, kPrepare);
    m.ids[0] = g;
    net.send(tree[g].parent, m);
  }
  void commit(int g) {
    act.commit_move(id, epoch, my_move(g));
  }
  void on_prepare(const Message& m) {
    const int g = m.ids[0];
    path_graph = g;
    path_child = m.sender;
    if (bfs[g].depth == 1) {  // the head: confirm down the path
      commit(g);
      Message c = msg(Stage::Path, kCommit);
      c.ids[0] = g;
      net.send(path_child, c);
      return;
    }
    Message f = msg(Stage::Path, kPrepare);
    f.ids[0] = g;
    net.send(tree[g].parent, f);
  }
  void on_commit(const Message& m) {
    const int g = m.ids[0];
    path_graph = g;
    commit(g);
    if (path_child >= 0) {
      Message c = msg(Stage::Path, kCommit);
      c.ids[0] = g;
      net.send(path_child, c);
    } else {
      Message rd = msg(Stage::Path, kReady);
      rd.ids[0] = g;
      net.send(tree[g].parent, rd);
    }
  }
  void on_ready(const Message& m) {
    const int g = m.ids[0];
    if (bfs[g].depth == 1) {
      act.start_push(id, epoch);
      return;
    }
    Message rd = msg(Stage::Path, kReady);
    rd.ids[0] = g;
    net.send(tree[g].parent, rd);
  }

  // ---------------------------------------------------------------- dispatch
  void receive(const Message& m) {
    if (m.epoch != epoch || poisoned) return;
    const int t = m.ids[5];
    if (t == kHello) {
      on_hello(m);
      return;
    }
    if (t == kFlags) {
      on_flags(m);
      return;
    }
    if (!flags_ready) {
      deferred.push_back(m);
      return;
    }
    switch (t) {
      case kVisited: on_visited(m); break;
      case kToken: on_token(m); break;
      case kBounce: on_bounce(m); break;
      case kReturn: on_return(m); break;
      case kDown:
        if (m.sender != dfs_parent) return;
        on_down(m);
        break;
      case kUp: on_up(m); break;
      case kDepth: on_depth(m); break;
      case kDsAck: on_dsack(m); break;
      case kParent: on_parent(m); break;
      case kPathOk: on_pathok(m); break;
      case kPrepare: on_prepare(m); break;
      case kCommit: on_commit(m); break;
      case kReady: on_ready(m); break;
      case kCons: on_cons(m); break;
      case kConsAck: on_cons_ack(m); break;
      default: break;
    }
  }
};

template <int D>
Agent<D>::Agent(int id, int team_size, const AgentDef& def, const LocalSensor<D>& sensor,
                const GoalHeuristic<D>& h, AgentNet& net, Actuator<D>& act)
    : impl_(std::make_unique<Impl>(id, team_size, def, sensor, h, net, act)) {}
template <int D>
Agent<D>::~Agent() = default;
template <int D>
void Agent<D>::begin_epoch(std::uint64_t e, int roster_min) {
  impl_->begin(e, roster_min);
}
template <int D>
void Agent<D>::receive(const Message& m) {
  impl_->receive(m);
}
template <int D>
void Agent<D>::set_heuristic(const GoalHeuristic<D>* h) {
  impl_->h = h;
  ++impl_->h_gen;  // fence keys change with the heuristic
}
template <int D>
int Agent<D>::id() const {
  return impl_->id;
}
template <int D>
std::string Agent<D>::debug_state() const {
  const Impl& m = *impl_;
  return "id " + std::to_string(m.id) + " flags_ready " + std::to_string(m.flags_ready) +
         " disc " + std::to_string(m.disc) + " round " + std::to_string(m.round) + " kind " +
         std::to_string(m.round_kind) + " own_ready " + std::to_string(m.own_ready) +
         " ups_pending " + std::to_string(m.ups_pending) + " up_sent " + std::to_string(m.up_sent) +
         " poisoned " + std::to_string(m.poisoned) + " nbrs " + std::to_string(m.nbrs.size()) +
         " cut " + std::to_string(m.is_cut) + " depth m/p " + std::to_string(m.bfs[0].depth) + "/" +
         std::to_string(m.bfs[1].depth) + " tree m children " + std::to_string(m.tree[0].children) +
         " leaf_known " + std::to_string(m.tree[0].leaf_known) + " pathok " +
         std::to_string(m.tree[0].path_ok.value_or(-1)) + " parent " + std::to_string(m.tree[0].parent) +
         " | p children " + std::to_string(m.tree[1].children) + " pathok " +
         std::to_string(m.tree[1].path_ok.value_or(-1)) + " parent " + std::to_string(m.tree[1].parent);
}
template <int D>
bool Agent<D>::poisoned() const {
  return impl_->poisoned;
}
template <int D>
std::span<const int> Agent<D>::communication_neighbours() const {
  return impl_->comm_ids;
}
template <int D>
std::span<const int> Agent<D>::sensing_neighbours() const {
  return impl_->sens;
}
template <int D>
std::span<const int> Agent<D>::motion_neighbours() const {
  return impl_->graph_nbrs[kMotion];
}
template <int D>
int Agent<D>::owned_fences() const {
  return impl_->owned_fences;
}

template class Agent<2>;
template class Agent<3>;

}  // namespace ripsnav
