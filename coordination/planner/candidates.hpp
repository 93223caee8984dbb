// Phase 2 of a planning step: the frontier candidates of one kind in the total order of their
// keys. Fence candidates (the virtual nodes of outer fence sides) and, per k = d-2 .. 0, the
// degenerate-k candidates; the vertex ones (k = 0) are kept per robot across steps.
#pragma once
#include <cstdint>
#include <span>
#include <vector>

#include "coordination/mission/step_plan.hpp"
#include "coordination/planner/edge_facts.hpp"
#include "coordination/planner/step_view.hpp"
#include "topology/degenerate.hpp"
#include "topology/fences.hpp"
#include "topology/order.hpp"

namespace ripsnav::planner_detail {

template <int D>
struct Candidate {
  CandidateKey key;
  FrontierKind kind;
  Vec<D> p;
};

// Why a vertex candidate was infeasible, and what made it so: Obstacle (static), BodyOverlap
// (body a), CutsSensingEdge (edge a-b). In a gathered band most of the 440,000 vertex
// candidates are infeasible for a body or an edge that has not moved since.
struct Blocked {
  Reject reason = Reject::None;
  int a = -1, b = -1;
  std::uint32_t made = 0;  // plan number it was decided in
};

template <int D>
struct Feasibility;  // its kept verdicts let a stream pass over known-blocked entries

// A candidate list put in key order on demand: [0, sorted) is in order and no later entry is
// smaller, and reading past it orders the next block (twice as long each time) by nth_element
// and sort. Keys are distinct, so the sequence equals that of sorting everything, and a step that
// examines the first few of 40,000 fence candidates pays for few.
template <int D>
struct OrderedOnDemand {
  std::vector<Candidate<D>> items;
  std::size_t sorted = 0;
  void reset() {
    items.clear();
    sorted = 0;
  }
  const Candidate<D>& at(std::size_t i) {
    while (i >= sorted) order_next_block();
    return items[i];
  }
  void order_next_block();
};

// One kind's candidates in key order: a sorted list, or a k-way merge of per-robot sorted lists
// (vertex candidates: 44 per robot, so sorting all 440,000 at 10k robots cost more than the few
// thousand a step examines).
template <int D>
class CandidateStream {
 public:
  explicit CandidateStream(const std::vector<Candidate<D>>& list) : list_(&list) {}
  explicit CandidateStream(OrderedOnDemand<D>& list) : ordered_(&list) {}
  // One sorted list of kept candidates (3D edges: Candidates::edge_found, verdicts in
  // skip_known->edge_blocked), passing over the known-blocked ones like the merge below.
  CandidateStream(const std::vector<DegenerateFrontierCandidate<D>>& flat, FrontierKind kind,
                  Feasibility<D>* skip_known)
      : flat_(&flat), kind_(kind), skip_(skip_known) {}
  // With `skip_known`, entries whose kept verdict still rejects them (an obstacle, an unmoved
  // body, a sensing edge still there: Feasibility::known_rejected) are passed over without a heap
  // visit (counted in skipped()): they would be rejected in their turn.
  // Lists flagged in `skip_lists` (a later push: robots that moved in the step, never viewers)
  // are left out.
  CandidateStream(const std::vector<std::vector<DegenerateFrontierCandidate<D>>>& lists,
                  FrontierKind kind, Feasibility<D>* skip_known = nullptr,
                  std::span<const std::uint8_t> skip_lists = {});
  bool next(Candidate<D>& c);
  // The robot and index in its list of the candidate next() gave (merged streams only).
  bool merged() const { return lists_ != nullptr; }
  // A kept flat list: last_index() is the index in it of the candidate next() gave.
  bool flat() const { return flat_ != nullptr; }
  int last_list() const { return last_list_; }
  int last_index() const { return last_index_; }
  int skipped() const { return skipped_; }
  // Entries not yet given by next() nor counted in skipped().
  std::int64_t remaining() const;

 private:
  struct Head {
    CandidateKey key;
    int list, index;
  };
  const std::vector<Candidate<D>>* list_ = nullptr;
  OrderedOnDemand<D>* ordered_ = nullptr;
  const std::vector<DegenerateFrontierCandidate<D>>* flat_ = nullptr;
  std::size_t at_ = 0;
  const std::vector<std::vector<DegenerateFrontierCandidate<D>>>* lists_ = nullptr;
  FrontierKind kind_ = FrontierKind::Degenerate0;
  std::vector<Head> heap_;
  int last_list_ = -1, last_index_ = -1;
  Feasibility<D>* skip_ = nullptr;  // its kept verdicts follow places (rewritten as read)
  int skipped_ = 0;
  int first_open(int list, int from);  // first index >= from not skipped (size if none)
};

template <int D>
struct Candidates {
  // This step's fence candidates, ordered on demand; nf: the number of fences.
  void fence_candidates(const StepView<D>& s, const EdgeFacts<D>& facts, OrderedOnDemand<D>& out,
                        int& nf);
  // k == 1 (3D): streams edge_found in place; k == 0: the per-robot vertex candidates. Both pass
  // over kept's known-blocked ones with skip_known (verdicts of regenerated entries reset).
  // A later push passes `moved`: simplices of moved robots only propose nothing (they have no
  // viewer), and their vertex lists are neither regenerated nor streamed.
  CandidateStream<D> degenerate_candidates(const StepView<D>& s, const EdgeFacts<D>& facts, int k,
                                           Feasibility<D>& kept, bool skip_known,
                                           std::span<const std::uint8_t> moved = {});
  // The passage kind (README, "Passage"): every robot's points on its geodesic descent path
  // within R - delta (GoalHeuristic::descent_path, one per r/2 of arc), key kind D, simplex the
  // robot, sample the index along its path; sorted.
  void passage_candidates(const StepView<D>& s, std::vector<Candidate<D>>& out) const;
  void vertex_degenerate(const StepView<D>& s, const PointKeyFn<D>& key, double half,
                         Feasibility<D>& kept, std::span<const std::uint8_t> moved);
  // 3D: edge_found := every edge's degenerate-1 candidates, sorted, regenerating only the edges
  // with an end that moved or changed its moved flag since they were made.
  void edge_degenerate(const StepView<D>& s, const EdgeFacts<D>& facts, const PointKeyFn<D>& key,
                       const DescentDirectionFn<D>& dir, double half, Feasibility<D>& kept,
                       std::span<const std::uint8_t> moved);

  std::vector<Fence<D>> prev_fences;  // this step's fences once fence_candidates ran
  // Heuristic values of prev_fences' nodes (positive, negative side), NaN where none: a fence
  // whose node did not move keeps its key without evaluating the heuristic again.
  std::vector<std::array<double, 2>> prev_keys;
  std::vector<std::array<double, 2>> keys_scratch;
  // Vertex degenerate candidates per robot, and the position and heuristic they were made for.
  std::vector<std::vector<DegenerateFrontierCandidate<D>>> deg_cache;
  std::vector<Vec<D>> deg_pos;
  std::vector<int> deg_todo, deg_donors;  // scratch of vertex_degenerate()
  std::vector<std::vector<DegenerateFrontierCandidate<D>>> deg_old;
  std::vector<std::vector<Blocked>> deg_old_blocked;
  const GoalHeuristic<D>* deg_of = nullptr;
  // Edge degenerate candidates (3D), sorted, and the ends' positions and moved flags they were
  // made for (a later push's candidates of an edge whose ends all moved are none). Their kept
  // verdicts (Feasibility::edge_blocked) follow them through every update.
  std::vector<DegenerateFrontierCandidate<D>> edge_found, edge_fresh, edge_merged;
  std::vector<Vec<D>> edge_pos;
  std::vector<std::uint8_t> edge_moved, edge_stale;
  std::vector<int> edge_todo;
  const GoalHeuristic<D>* edge_of = nullptr;
};

}  // namespace ripsnav::planner_detail
