// What one planning step decides, whoever plans it (the centralized Planner, the in-process
// agents, the DDS team): the plan's types and the StepPlanner interface the mission runs. It is
// planner-free, so the DDS world process (ripsnav::mission only) links no Planner.
#pragma once
#include <atomic>
#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "coordination/mission/heuristic.hpp"
#include "coordination/mission/move.hpp"
#include "topology/order.hpp"

namespace ripsnav {

// Passage: a point on a robot's geodesic descent path within R - delta (README, "Passage").
enum class FrontierKind : std::uint8_t { Fence, Degenerate1, Degenerate0, Passage };
const char* to_string(FrontierKind k);  // "fence", "degenerate-1", "degenerate-0", "passage"

// Why a candidate was not used. Feasibility reasons first, then tail reasons.
enum class Reject : std::uint8_t {
  None,
  NoVirtualNode,     // fence with an outer side but no point at R - delta (too wide / degenerate)
  Obstacle,          // body does not fit: out of bounds or within r of an obstacle
  BodyOverlap,       // within 2r of another robot
  CutsSensingEdge,   // a current sensing segment passes within r of the node
  NotVisible,        // no fence robot has a motion-clear, body-free line to the node
  NoProgress,        // no reachable leaf is farther from the goal than the node by eta
  PushBlocked,       // every progressing, non-cut leaf had a blocked push
  CapReached,        // not examined: per-step candidate cap
};
const char* to_string(Reject r);

// Cancelled: the decentralized runtime could not finish the step (a message lost beyond its
// retries, an inconsistent discovery); nobody moved and the next step tries again.
enum class PlanStatus : std::uint8_t { Moved, FixedPoint, Cancelled };

// Messages of one decentralized step (StepPlan::net), per stage (coordination/agent.hpp).
struct StepTraffic {
  std::uint64_t messages = 0;                // transmissions (a broadcast counts once)
  std::array<std::uint64_t, 7> by_stage{};   // index = Stage (0 unused)
  double converge_sim_ms = 0;                // simulated time from the first send to idle
  int robots = 0;
};

// Where a step's planning time goes (StepPlan::phase_ms), for benchmarks and profiling:
// Complex = moves detected, Rips complex updated; Edges = sight, swept and push clearance of the
// edges; Graphs = CSR graphs, cut vertices, heuristic values, indices; Fences = fences and their
// candidates; Search = candidates tried (feasibility, trees, tails, pushes, degenerate kinds).
enum class PlanPhase : std::uint8_t { Complex, Edges, Graphs, Fences, Search };
inline constexpr std::size_t kPlanPhases = 5;

template <int D>
struct CandidateRecord {
  CandidateKey key;
  FrontierKind kind;
  Vec<D> p;
  Reject reason = Reject::None;
  int push = 0;  // which push of the step examined it (0 = the first)
};

// Push 2, 3, ... of a step (issue 16, "Several pushes per step"): planned on the configuration
// the earlier pushes leave, from robots that have not moved in the step. Its moves follow the
// earlier pushes' in StepPlan::moves, with Move::push = its index (1 for the second push).
template <int D>
struct PushPlan {
  FrontierKind kind = FrontierKind::Fence;
  CandidateKey key;
  Vec<D> frontier = Vec<D>::Zero();
  std::vector<int> simplex;
  std::vector<int> viewers;
  int tail = -1;
  std::vector<int> path;  // tail, ..., head
};

template <int D>
struct StepPlan {
  PlanStatus status = PlanStatus::FixedPoint;
  FrontierKind kind = FrontierKind::Fence;
  CandidateKey key;
  Vec<D> frontier = Vec<D>::Zero();
  std::vector<int> simplex;   // fence / degenerate simplex of the frontier node
  std::vector<int> viewers;   // its robots that link to the node
  int tail = -1;
  // A bridge step: no candidate made progress, and this one's viewers lie in several motion
  // components; its tail was chosen without the progress test (README, "Bridge").
  bool bridge = false;
  std::vector<int> path;          // tail, ..., head
  // Every push's moves in sequential order: push 0 (head first, tail last), then each later
  // push's. The mission runner sets their times (t_start, t_end) from the schedule.
  std::vector<Move<D>> moves;
  std::vector<PushPlan<D>> later;  // pushes 1, 2, ... after the one above (empty: one push)
  // Pre-step facts, for steps.csv and explain.
  int comm_components = 0;
  int sensing_components = 0;
  int motion_components = 0;  // of the motion-clear sensing graph (trees live in one)
  // Recorded plans only: per motion component, its size and the largest heuristic value of a
  // possible tail (non-cut robot); a candidate can progress only below that value.
  std::vector<int> component_size;
  std::vector<double> component_best;
  // Recorded plans only: each robot's motion component and the sensing edges between two of
  // them (sight clear, capsule not), for explain's stranded-robot report.
  std::vector<int> motion_label;
  std::vector<std::array<int, 2>> split_edges;
  int num_fences = 0;
  int candidates_examined = 0;  // (vertex candidates known to be infeasible count when skipped)
  // Of those, rejected without a tree: every viewer's move to the node was blocked (unrecorded
  // plans only; a recorded plan grows the trees to name the reason).
  int trees_skipped = 0;
  bool retried = false;  // the first push needed the retry pass (PlannerDef::retry_candidates)
  bool passage = false;  // ... and the passage pass (PlannerDef::passage_candidates)
  std::array<double, kPlanPhases> phase_ms{};  // wall-clock per PlanPhase
  std::vector<CandidateRecord<D>> records;  // filled only when recording
  bool decentralized = false;               // net below is meaningful
  StepTraffic net;
};

// Pushes of a plan: 0 when nothing moves.
template <int D>
int push_count(const StepPlan<D>& p) {
  return p.status == PlanStatus::Moved ? 1 + static_cast<int>(p.later.size()) : 0;
}

// What the mission runner plans with: the centralized Planner or the decentralized runtime.
template <int D>
class StepPlanner {
 public:
  virtual ~StepPlanner() = default;
  virtual void set_heuristic(const GoalHeuristic<D>* h) = 0;
  virtual StepPlan<D> plan(std::span<const Vec<D>> pos, bool record = false) = 0;
  // While *busy reads true, another thread of this process works beside the plans (the previous
  // step's certificate), so a planner with parallel loops leaves it a core. A speed hint only:
  // plans are the same at any thread count. nullptr: nobody.
  virtual void share_cores_with(const std::atomic<bool>* busy) { (void)busy; }
};

}  // namespace ripsnav
