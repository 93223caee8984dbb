// One robot of the decentralized runtime (thesis Ch. 5, with the project's fixes). An Agent knows
// only what a real robot knows: its id and position, what its LocalSensor reports within R, the
// team roster (ids), the map (for the goal heuristic) and the messages it receives. Everything
// else it learns from messages; the types enforce it (an Agent holds no positions but its own,
// its neighbours' from their messages, and no Environment).
//
// One step (epoch e) runs these stages; every message carries e and its stage, older epochs are
// ignored. Decisions equal the centralized Planner's (tested step by step); what each robot
// decides, and from what, heads each stage's file (agent_<stage>.cpp). In short:
//   1 Discover (Alg. 1): HELLO (position, heuristic value) to the robots in range; each robot
//     decides its half of every edge fact (sight, swept clearance, 2r push clearance) from the
//     bodies it knows and its own obstacle sensing, and sends them (FLAGS); an edge's facts are
//     the AND of both halves, which is exact because every body and obstacle that matters lies
//     within R of one endpoint. Fences and degenerate candidates follow from neighbour positions.
//   2 Tree: a depth-first token over the sensing graph from the lowest id gives every robot its
//     cut-vertex status (Tarjan's low values, returned with the token) and the team's
//     aggregation tree (the DFS tree) for the rounds below; or (AgentDef::echo_tree) an echo
//     flood beside the token gives a shallower tree and the rounds start before the token is back.
//   Sensing: one LocalSensor::sense batch per robot and stage (discovery edges, a kind's
//   candidates, a CHECK's witnesses), the tests without sensing first.
//   3 Frontier (Alg. 2): rounds on the aggregation tree. QUERY: the least untried candidate of the
//     current kind (owners = lowest vertex of the simplex); CHECK: the candidate and its vertices
//     are broadcast down and every robot witnesses for its own body and edges (body overlap,
//     sensing edges cut, viewer sight, head move, anchors). Fixed point when no kind has one.
//   4 Tail (Alg. 3, fixed): BFS hop depths by an asynchronous flood with Dijkstra-Scholten
//     termination over motion-clear edges (then push-clear), parents by the centralized
//     tie-break (key, id) chosen once depths are final, leaf status from the children's
//     PARENT messages, path clearance flowing down the tree (PATHOK); the deepest qualifying leaf
//     by a convergecast (depth desc, heuristic desc, id) instead of the thesis's flood.
//   5 Path (Alg. 4, fixed): PREPARE tail -> head, COMMIT head -> tail, READY tail -> head; the
//     head moves to the frontier node (not to its own position), each robot into the position
//     its parent vacated. Nobody moves before READY reached the head (commit protocol).
//   6 Degenerate frontiers: stage 3 again for the kinds degenerate-(d-2) .. degenerate-0.
#pragma once
#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "coordination/mission/defs.hpp"
#include "coordination/mission/heuristic.hpp"
#include "coordination/mission/move.hpp"
#include "coordination/mission/transport.hpp"
#include "topology/order.hpp"

namespace ripsnav {

// One query of a sensing batch (LocalSensor::sense).
enum class SenseKind : std::uint8_t { BodyFits, SweptClear, SightClear };
template <int D>
struct SenseQuery {
  SenseKind kind = SenseKind::BodyFits;
  Vec<D> a = Vec<D>::Zero(), b = Vec<D>::Zero();  // BodyFits: a (b unused)
  bool if_prev = false;  // asked only when the previous query of the batch held (else false)
};

// What one robot can sense. Every query's points must lie within R of the robot's own centre
// (capsule and body queries then reach R + r: a robot senses obstacles up to its body's width
// beyond R). The simulation answers from the world; a recording proxy checks the ranges (test).
template <int D>
class LocalSensor {
 public:
  virtual ~LocalSensor() = default;
  virtual Vec<D> self() const = 0;
  // A body of radius r at p fits (bounds, obstacles).
  virtual bool body_fits(const Vec<D>& p) const = 0;
  // A body of radius r moving a -> b keeps r from obstacles and stays in bounds.
  virtual bool swept_clear(const Vec<D>& a, const Vec<D>& b) const = 0;
  // The segment a-b touches no obstacle.
  virtual bool sight_clear(const Vec<D>& a, const Vec<D>& b) const = 0;
  // A batch: out[i] = query i's answer (0/1), asked in order exactly as the calls above (a
  // skipped if_prev query is 0). One sensing pass of a real robot; one round trip in DDS mode.
  virtual void sense(std::span<const SenseQuery<D>> qs, std::vector<std::uint8_t>& out) const {
    out.assign(qs.size(), 0);
    for (std::size_t i = 0; i < qs.size(); ++i) {
      const SenseQuery<D>& q = qs[i];
      if (q.if_prev && (i == 0 || out[i - 1] == 0)) continue;
      out[i] = q.kind == SenseKind::BodyFits     ? body_fits(q.a)
               : q.kind == SenseKind::SweptClear ? swept_clear(q.a, q.b)
                                                 : sight_clear(q.a, q.b);
    }
  }
};

// A robot's network port: its own id is stamped by the transport, it cannot send as another.
class AgentNet {
 public:
  virtual ~AgentNet() = default;
  virtual void send(int to, const Message& m) = 0;
  virtual void broadcast(const Message& m) = 0;  // unreliable, to whoever is in range
  // To known neighbours (reliable when the link layer is; a plain broadcast otherwise).
  virtual void broadcast_to(const Message& m, std::span<const int> receivers) = 0;
  virtual double now() const = 0;
  virtual void call_at(double t_ms, std::function<void()> fn) = 0;
};

enum class SentPart : std::uint8_t { Decide, Path };

// What the agents report to the world (the simulator moves bodies, the runner logs decisions).
template <int D>
class Actuator {
 public:
  virtual ~Actuator() = default;
  // A committed robot's move of epoch e (from its position to its parent's old one, or to f).
  virtual void commit_move(int robot, std::uint64_t epoch, const Move<D>& mv) = 0;
  // The head received READY: the push of epoch e starts (head first).
  virtual void start_push(int head, std::uint64_t epoch) = 0;
  // The root's outcome of epoch e: the frontier and tail, or a fixed point (tail = -1).
  virtual void decided(std::uint64_t epoch, int tail, const CandidateKey& key, const Vec<D>& f,
                       std::span<const int> viewers, int candidates_examined, bool bridge) = 0;
  // Robot has sent every message of epoch e that `part` makes it send: Decide once it passed
  // DECIDE on to its children and its DFS token work is over (every robot), Path once its last
  // message of the push is out (the push's robots). Reporting only: the DDS world takes each
  // robot's message counts then instead of asking for them after the step.
  virtual void sent_all(int robot, std::uint64_t epoch, SentPart part) {
    (void)robot, (void)epoch, (void)part;
  }
};

// How the team agrees on the least candidates (stage 3): a convergecast on the aggregation tree
// (batches of k candidates, about two messages per robot per batch plus one per 8 doubles of
// payload), or the thesis's flooding (one candidate at a time; every robot re-sends on every
// improvement; messages grow with the team's diameter). Same decisions.
enum class Consensus : std::uint8_t { Tree, Flood };

// The root's batched candidate checks in one epoch (reporting and tests; not used by decisions).
struct BatchStats {
  int batches = 0;            // CHECK rounds
  int largest = 0;            // most candidates in one CHECK
  int winner_index = -1;      // the winner's index in its batch (-1: none)
  int winner_batch_size = 0;  // the size of the winner's batch
  bool cap_in_batch = false;  // the candidate cap ended a kind with candidates of a batch left
  bool retried = false;       // the retry pass ran (PlannerDef::retry_candidates)
  bool token = false;         // the DFS token ran (echo tree: some robot may be a cut vertex)
  bool passage = false;       // the passage pass ran (PlannerDef::passage_candidates)
  int floods_skipped = 0;     // tail searches not flooded: the viewers' components are known incapable
};

struct AgentDef {
  PlannerDef planner;
  RobotDef robot;
  // Upper bound of one message's latency (ms): the neighbour discovery window. A robot that
  // hears a neighbour's FLAGS without its HELLO (a later or lost message) refuses to go on, and
  // the step is cancelled (nobody moves).
  double latency_bound_ms = 1.0;
  int hello_repeats = 1;  // HELLO copies (for lossy links), spaced latency_bound_ms apart
  double flood_hold_ms = 0.0;
  Consensus consensus = Consensus::Tree;  // hop-tree floods: delay that coalesces a robot's improvements
  // The rounds' aggregation tree: false, the DFS tree (deep: about one level per robot); true,
  // the tree of an echo flood over the sensing edges that runs beside the token (as shallow as
  // its first arrivals; 2 more messages per sensing edge), and the first QUERY and CHECK rounds
  // run while the token still travels (the root waits for it before it takes a batch's verdicts
  // or decides). Same decisions; a round costs two hops per level, so this shortens every step
  // on a wall-clock network (DDS).
  bool echo_tree = false;
  // With the echo tree: a robot tells from its FLAGS alone whether it is a cut vertex when it can
  // (its sensing neighbours joined by edges among the robots it hears: no; a group of them whose
  // robots see nobody it does not hear: yes); the echo brings up the sums, the largest h of a
  // non-cut robot and how many could not tell, and the root waits for the token only when one
  // could not. The token still runs (its results are the same). False: the root always waits.
  bool token_when_needed = true;
};

enum class Stage : std::uint8_t {
  Discover = 1,
  Tree = 2,
  Frontier = 3,
  Tail = 4,
  Path = 5,
  Degenerate = 6,
};
inline constexpr int kStages = 7;  // counters index stages 0..6
const char* to_string(Stage s);

template <int D>
class Agent {
 public:
  Agent(int id, int team_size, const AgentDef& def, const LocalSensor<D>& sensor,
        const GoalHeuristic<D>& h, AgentNet& net, Actuator<D>& act);
  ~Agent();
  Agent(const Agent&) = delete;
  Agent& operator=(const Agent&) = delete;

  // Starts epoch e at the current time (all robots start together: the previous push ended).
  // `roster_min` is the lowest id of the active team (the DFS root).
  void begin_epoch(std::uint64_t e, int roster_min);
  void receive(const Message& m);
  void set_heuristic(const GoalHeuristic<D>* h);
  int id() const;
  bool poisoned() const;  // refused this epoch (inconsistent discovery)
  std::string debug_state() const;

  // Reporting for the harness (not used by decisions): this epoch's LOS neighbours and motion
  // neighbours, owned fences.
  std::span<const int> communication_neighbours() const;
  std::span<const int> sensing_neighbours() const;
  std::span<const int> motion_neighbours() const;
  int owned_fences() const;
  // Candidates this robot left out of its QUERY replies this epoch because they cannot win (once
  // per reply; reporting and tests).
  int dropped_candidates() const;
  BatchStats batch_stats() const;  // the root's; zeros at other robots

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace ripsnav
