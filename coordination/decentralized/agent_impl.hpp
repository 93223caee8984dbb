// Private to coordination/decentralized/agent*.cpp: one robot's state, one small struct per stage,
// and the steps of each stage (defined in the file named next to it). Every stage file
// instantiates its own member functions for D = 2 and 3; agent.cpp instantiates Agent<D>.
#pragma once
#include <algorithm>
#include <array>
#include <cstdint>
#include <limits>
#include <optional>
#include <span>
#include <utility>
#include <vector>

#include "coordination/decentralized/agent.hpp"
#include "coordination/decentralized/agent_messages.hpp"

namespace ripsnav {

template <int D>
struct Agent<D>::Impl {
  using Mt = agent_detail::Mt;
  using LeafKey = agent_detail::LeafKey;

  // ---------------------------------------------------------------- the robot (agent.cpp)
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

  // One sensing batch per robot and stage (reused): the queries, then their answers.
  std::vector<SenseQuery<D>> sense_q;
  std::vector<std::uint8_t> sense_a;
  void sense_batch() {
    if (sense_q.empty()) sense_a.clear();
    else sensor.sense(sense_q, sense_a);
  }

  Impl(int id_, int n_, const AgentDef& d, const LocalSensor<D>& s, const GoalHeuristic<D>& h_,
       AgentNet& net_, Actuator<D>& a);
  void begin(std::uint64_t e, int roster_min);
  void receive(const Message& m);

  Message msg(Stage st, Mt t) const {
    Message m;
    m.epoch = epoch;
    m.stage = static_cast<std::uint8_t>(st);
    m.ids[5] = t;
    return m;
  }
  static int index_of(const std::vector<int>& v, int j) {
    auto it = std::lower_bound(v.begin(), v.end(), j);
    return it != v.end() && *it == j ? static_cast<int>(it - v.begin()) : -1;
  }

  // ---------------------------------------------------------------- stage 1 (agent_discover.cpp)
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
    std::vector<std::pair<int, std::uint8_t>> listed;  // its halves of its edges (its FLAGS), by id
  };
  struct View {
    std::vector<Nbr> nbrs;  // sorted by id
    bool flags_sent = false;
    bool flags_ready = false;
    std::size_t nbrs_complete = 0;  // neighbours whose FLAGS chunks all arrived
    std::vector<int> comm_ids, sens, graph_nbrs[2];  // ids ascending; graph 0 motion, 1 push
    std::vector<Message> deferred;                   // tree-stage messages before flags_ready
    // Sensing edges between two of my neighbours (both halves from their FLAGS), lower id first.
    std::vector<std::pair<int, int>> nbr_edges;
    std::vector<std::pair<Vec<D>, Vec<D>>> nbr_edge_pos;
  };
  View view;

  // Obstacle answers of last epoch's edges: obstacles do not move, so an edge whose two ends are
  // where they were keeps its sight and swept clearance (a real robot would not re-scan either).
  struct EdgeMemo {
    int id;
    Vec<D> self, other;
    bool sight, swept;
  };
  // Last epoch's view, for the robots whose neighbourhood did not move: my halves of the edge
  // facts (they depend on my position, the positions I heard and the static obstacles) and my
  // fence candidates. A real robot would not re-scan what it saw still.
  struct Seen {
    int id;
    Vec<D> p;
    bool operator==(const Seen&) const = default;
  };
  struct Memo {  // kept across epochs
    std::vector<EdgeMemo> edges, edges_next;
    std::vector<Seen> seen_prev, seen_now;
    Vec<D> pos_prev = Vec<D>::Constant(std::numeric_limits<double>::quiet_NaN());
    std::vector<std::uint8_t> halves_prev;
    bool same_neighbourhood = false;
  };
  Memo memo;

  const Nbr* nbr(int j) const {
    auto it = std::lower_bound(view.nbrs.begin(), view.nbrs.end(), j, [](const Nbr& a, int b) { return a.id < b; });
    return it != view.nbrs.end() && it->id == j ? &*it : nullptr;
  }
  Nbr* nbr(int j) { return const_cast<Nbr*>(std::as_const(*this).nbr(j)); }
  void discover_start();
  void on_hello(const Message& m);
  const EdgeMemo* recall(int j, const Vec<D>& other) const;
  std::pair<bool, bool> bodies_clear_of_edge(const Vec<D>& b, int skip) const;
  void my_halves(std::vector<int>& ids, std::vector<std::uint8_t>& fl);
  void send_flags();
  std::vector<int> ids_of_nbrs() const;
  void on_flags(const Message& m);
  void check_flags_ready();
  void build_nbr_edges();
  void poison();

  // ---------------------------------------------------------------- candidates (agent_candidates.cpp)
  struct Cand {
    CandidateKey key;
    Vec<D> p;
  };
  // A candidate as QUERY and CHECK carry it: key, node and the simplex's vertices.
  struct Current {
    CandidateKey key;
    Vec<D> p = Vec<D>::Zero();
    int nv = 0;
    std::array<Vec<D>, 3> verts{};
    int serial = -1;  // tags the tail stage's messages (serial_of: its CHECK's round, its index)
  };
  struct Candidates {
    // Candidates owned (lowest vertex of the simplex), per kind index, sorted; built lazily.
    // Index D: the passage kind (agent_degenerate.cpp, build_passage).
    std::vector<Cand> owned[4];
    bool built[4] = {false, false, false, false};
    // Candidates that passed the owner's local tests, waiting for its one sensing batch
    // (sense_pending); sole: the owner is the only possible viewer (its swept move is asked too).
    std::vector<std::pair<Cand, bool>> pending;
    int owned_fences = 0;
    int dropped = 0;  // this epoch: left out of QUERY (owner_drops)
    // Last epoch's fences (kept across epochs, see fences_memo_valid).
    std::vector<Cand> memo_fences;
    int memo_owned_fences = 0;
    std::vector<int> memo_sens;
    std::vector<std::pair<int, int>> memo_nbr_edges;
    std::uint64_t h_gen = 0, memo_h_gen = 0;
    bool memo_valid = false;
  };
  Candidates cands;

  void build_owned(int k);
  bool fences_memo_valid() const;
  bool known_body_near(const Vec<D>& a, const Vec<D>& b, double c, bool strict, int skip_a,
                       int skip_b) const;
  bool locally_infeasible(const Vec<D>& p, bool sole_viewer, bool relay = false) const;
  void sense_pending(int k);
  void build_fences();
  Vec<D> vertex_pos(int v) const;
  int witness(const Current& c, bool ask, std::size_t& at);
  // Degenerate kinds and the passage kind (agent_degenerate.cpp).
  void build_passage();
  void build_degenerate(int k);

  // ---------------------------------------------------------------- stage 2 (agent_dfs.cpp)
  struct Dfs {
    int disc = -1, low = 0, parent = -1, counter = 0;
    std::vector<int> sens_disc;  // per sens index, -1 unknown
    std::vector<std::uint8_t> sens_child;
    std::vector<int> children;
    std::size_t next_try = 0;
    int trying = -1, trying_disc = -1;
    bool is_cut = false;
    double agg[4] = {0, 0, 0, 0};  // subtree: robots, motion edges, push edges, fences
    double max_h = std::numeric_limits<double>::lowest();  // subtree: the largest h of a non-cut robot
  };
  Dfs dfs;
  // The rounds' aggregation tree: the DFS tree, or the echo flood's (AgentDef::echo_tree).
  struct AggTree {
    int parent = -1;
    std::vector<int> children;  // ascending
    std::size_t heard = 0;      // echo: sensing neighbours heard (a JOIN or an ECHO each)
    bool joined = false, done = false;
    bool dfs_done = false;      // root: the token came back (or is not needed)
    // Echo convergecast (token_when_needed): the subtree's robots, motion edges, push edges; the
    // largest h of a robot that knows alone it is no cut vertex; how many do not know.
    double sum[3] = {0, 0, 0};
    double max_h = std::numeric_limits<double>::lowest();
    int unsure = 0;
    void (Impl::*resume)() = nullptr;  // root: the controller's step that waits for it
  };
  AggTree atree;

  void dfs_start();
  void dfs_visited_broadcast();
  void dfs_advance(bool announce);
  void dfs_send(Message& m, int to, bool announce);
  void note_visited(int sender, int disc);
  void on_token(const Message& m);
  void on_visited(const Message& m);
  void on_bounce(const Message& m);
  void on_return(const Message& m);
  void tree_done();
  void root_start();
  bool await_dfs(void (Impl::*fn)());
  void echo_start();
  void on_join(const Message& m);
  void on_echo(const Message& m);
  void echo_check();
  bool skip_token() const;
  int local_cut() const;
  void echo_root_done();

  // ---------------------------------------------------------------- stage 3 rounds (agent_rounds.cpp)
  struct Rounds {
    int round = -1, kind = 0;
    bool started = false;
    std::vector<Message> down_parts;
    int down_expected = 0;
    int ups_pending = 0;
    std::vector<std::vector<Message>> up_parts;  // per child index
    bool own_ready = false, up_sent = false;
  };
  Rounds rnd;
  // The candidate of the current tail rounds, as every robot selected it from the batch.
  Current cur;
  struct Query {  // the QUERY accumulator: the subtree's k least candidates, ascending
    std::vector<Current> list;
    int k = 1;
  };
  Query query;
  // The candidates of the last CHECK (the next k in the total order), as every robot received
  // them, and the witness bits per candidate: this robot's subtree's OR; the root's, the team's.
  struct Batch {
    std::vector<Current> c;
    std::vector<int> bits;
    int round = -1;  // its CHECK's round
  };
  Batch batch;
  struct Check {  // the bridge pass's viewer labels (max), and the root's verdict sent down with BFS
    int slot_labels[3] = {-1, -1, -1};
    int viewers = 0, head_block = 0, anchors = 0;
  };
  Check check;

  Stage cand_stage() const { return ctl.ki == 0 ? Stage::Frontier : Stage::Degenerate; }
  static int serial_of(int round, int idx) { return round * agent_detail::kSerialStride + 1 + idx; }
  static int simplex_size(const CandidateKey& k);
  static void put_cand(const Current& c, std::vector<double>& out);
  std::size_t get_cand(std::span<const double> in, std::size_t at, Current& c) const;
  std::vector<Message> list_messages(Stage st, Mt t, int rk, std::span<const Current> list) const;
  void parse_list(std::span<const Message> parts, std::vector<Current>& out) const;
  Current owned_current(const Cand& c) const;
  Stage round_stage(int rk) const;
  void root_round(int rk, std::vector<Message> parts);
  Message down_msg(int rk) const;
  void on_down(const Message& m);
  void start_round();
  void start_query(const Message& m);
  void start_first_query();
  bool implicit_first_query() const { return def.echo_tree && def.consensus == Consensus::Tree; }
  std::vector<Message> early_ups;  // round 0's UPs that came before my echo was over
  bool owner_drops(const CandidateKey& k) const;
  // This step: the least key at which a flood that reached me found no capable robot (+inf).
  double my_incapable = std::numeric_limits<double>::infinity();
  void start_check();
  void reset_tail_state();
  void select(int idx);
  int slot_in(const Current& c) const;
  int my_slot() const { return slot_in(cur); }
  bool progress_noncut() const;
  bool tail_candidate() const;
  void on_up(const Message& m);
  void combine(std::span<const Message> parts);
  void maybe_up();

  // ---------------------------------------------------------------- root controller (agent_controller.cpp)
  struct Controller {
    int ki = 0;  // every robot: the kind index of the current QUERY
    int searched = 0, examined = 0;
    // The pass's tree-search cap (max_candidates; retry_candidates in the retry pass) and whether
    // a kind of the pass stopped at it.
    int cap = 0;
    bool cap_hit = false, retried = false;
    // The passage pass (kind index D) ran / is running: after the retry, before the bridge.
    bool passage = false, in_passage = false;
    int k = 1;             // the next QUERY's batch size (adaptive: doubles with each batch of a kind)
    std::size_t next = 0;  // the batch's next candidate in the total order
    // Kept across epochs: how many candidates each kind examined when it was last searched; a
    // kind's first batch is that many (consecutive steps of a degenerate phase examine alike).
    int hint[3] = {1, 1, 1};
    int kind_start = 0;    // examined when the current kind began
    bool has_last = false;
    CandidateKey last;
    std::vector<int> graphs_left;
    std::uint64_t push_edges = 0, motion_edges = 0;
    BatchStats stats;
    // Root, this step: per robot the least key at which a flood from it (among the viewers) found
    // no capable robot (+inf: none yet); see known_incapable.
    std::vector<double> incapable;
    // Root: the last flood found no capable robot at notice_key; not yet told (root_round).
    bool notice = false;
    double notice_key = 0;
  };
  Controller ctl;

  void next_query();
  void next_kind();
  void start_kind(int ki);
  void reject_current();
  bool known_incapable(const Current& c) const;
  void scan_batch();
  bool check_passes(int i);
  void round_done();
  void flood_done();
  void bfs_round(int g, int idx);
  void tree_round(int g);
  void tree_result(bool found);
  void decide_tail(int tail_id, int g);
  void decide_fixed();

  // ---------------------------------------------------------------- flooding consensus (agent_consensus.cpp)
  struct Cons {  // one kFlood round
    int ds_parent = -2;  // -2 idle, -1 the initiator (the root), else the engaging neighbour
    int deficit = 0;
    bool sent = false;
    bool has = false;
    CandidateKey key;
  };
  struct ConsState {
    Cons now;
    std::vector<Message> early;  // kCons of a round this robot has not started yet
  };
  ConsState cons;

  void cons_start();
  void cons_send();
  void on_cons(const Message& m);
  void on_cons_ack(const Message& m);
  void cons_try_finish();
  void cons_done();

  // ---------------------------------------------------------------- stage 4 hop depths (agent_hop_depth.cpp)
  struct Bfs {
    int depth = agent_detail::kInf;
    std::vector<int> nd;  // per graph neighbour: least depth heard
    int deficit = 0;
    int ds_parent = -2;  // -2 idle, -1 the virtual root (a viewer), else a neighbour id
    bool capable = false;
    bool root_done = false;
    bool send_pending = false;  // an improvement waits for its coalesced send
    int send_gen = 0;
  };
  Bfs bfs[3];  // motion, push, motion-component labels
  struct Waves {
    // Hop-tree flood: DEPTH links sent and received this CHECK (termination by counting waves).
    double flood_sent = 0, flood_recv = 0;
    double acc_sent = 0, acc_recv = 0;  // a wave's subtree sums
    int acc_pending = 0;
    bool capable = false;
    // Root: the previous wave's sums, and the waves so far.
    double prev_sent = -1, prev_recv = -1;
    int prev_pending = 1, count = 0;
  };
  Waves wave;

  const std::vector<int>& flood_nbrs(int g) const { return view.graph_nbrs[g == agent_detail::kLabels ? agent_detail::kMotion : g]; }
  void start_bfs(const Message& m);
  void bfs_send(int g);
  void bfs_changed(int g);
  bool capable_here(int g) const;
  void bfs_start_root(int g);
  static bool offer_depth(Bfs& b, std::size_t k, int offer);
  void on_depth(const Message& m);
  bool flood_terminated();
  void add_own_wave();
  void start_wave();

  // ---------------------------------------------------------------- bridge pass (agent_bridge.cpp)
  struct Bridge {
    bool active = false;  // every robot: the current rounds belong to the bridge pass
    int mlabel = -1;      // my motion component: the least id in it
    int count = 0;        // the COUNT accumulator
  };
  Bridge bridge;

  void label_start();
  void on_label(const Message& m);
  void bfs_try_finish(int g);
  void on_dsack(const Message& m);
  bool viewers_span_components() const;
  void count_done();

  // ---------------------------------------------------------------- stage 4 hop trees (agent_hop_tree.cpp)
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
  struct Tail {
    Tree tree[2];
    std::vector<std::pair<int, int>> pending_parent[2];  // (sender, its parent) before tree_start
    std::vector<int> scratch_ids;
    // The TREE and CAP rounds' accumulators.
    int graph = 0;
    std::optional<LeafKey> best;
    int count = 0;
    int cap_count = 0;
    LeafKey cap_key;
  };
  Tail tail;

  void start_tree(const Message& m);
  void start_cap(const Message& m);
  void tree_start(int g);
  void on_parent(const Message& m);
  void apply_parent(int g, int sender, int parent);
  void on_pathok(const Message& m);
  void on_pathok_from(int g, int from, bool ok);
  void tree_progress(int g);

  // ---------------------------------------------------------------- stage 5 (agent_commit.cpp)
  struct Path {
    int graph = 0, child = -1;
  };
  Path path;
  // What this robot has finished sending this epoch (Actuator::sent_all): its DFS token work,
  // DECIDE passed on to its children, and Decide already reported.
  struct Sent {
    bool dfs = false, decide = false, reported = false;
  };
  Sent sent;
  void sent_part(bool& done);  // sent.dfs or sent.decide
  void sent_dfs() { sent_part(sent.dfs); }
  void sent_decide() { sent_part(sent.decide); }

  Move<D> my_move(int g) const;
  void start_path(int g);
  void commit(int g);
  void on_prepare(const Message& m);
  void on_commit(const Message& m);
  void on_ready(const Message& m);
};

}  // namespace ripsnav
