// Phase 4 of a planning step: for a feasible candidate, the BFS hop tree of the push-clear (then
// motion-clear) graph from its viewers and the first qualifying leaf whose push is clear, as the
// tail; the per-step heuristic values and the per-component bound that skips hopeless candidates.
#pragma once
#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "coordination/mission/step_plan.hpp"
#include "coordination/planner/candidates.hpp"
#include "coordination/planner/edge_facts.hpp"
#include "coordination/planner/push.hpp"
#include "coordination/planner/step_view.hpp"
#include "geometry/point_grid.hpp"
#include "topology/graph.hpp"

namespace ripsnav::planner_detail {

// anchor_for(): the node needs no anchor (another viewer links it), or none was found.
inline constexpr int kNoAnchorNeeded = -1, kNoAnchor = -2;

// One tree search's scratch and its anchor (Planner::try_kind runs several at once, each with
// its own).
template <int D>
struct TreeSearch {
  HopTree tree;
  std::vector<std::uint8_t> wanted;  // possible tails of the candidate being searched
  std::vector<int> leaves, path;
  PushCheck<D> push;
  int anchor = kNoAnchorNeeded;  // of the tail found (a one-robot path's anchor)
};

template <int D>
struct Tails {
  // hk and comp_best for this step (after facts.build_graphs, which found `components`; for a
  // later push set `later` first, after facts.build_later_graphs).
  void prepare(const StepView<D>& s, const EdgeFacts<D>& facts, int components);
  // A new step's later pushes on C0's sensing graph g0: forgets the memoized links that g0's
  // changes since the last call can have changed (link_ok depends on g0 alone), keeps the rest.
  void begin_later(const CsrGraph& g0);
  // On success fills plan's move fields and ts.anchor and returns None. bridging: the bridge
  // pass of plan(), no progress test, motion-clear trees only. bodies: the robots at s.pos.
  // Reads this step's state only (after prepare() and, unless bridging, push_labels()), so
  // searches with their own ts and plan may run at once.
  Reject find_tail(const StepView<D>& s, const EdgeFacts<D>& facts, const PointGrid<D>& bodies,
                   TreeSearch<D>& ts, const Candidate<D>& c, const std::vector<int>& viewers,
                   bool bridging, StepPlan<D>& plan) const;
  // find_tail() on one graph (facts.push or facts.motion).
  Reject tail_in(const CsrGraph& g, const StepView<D>& s, const EdgeFacts<D>& facts,
                 const PointGrid<D>& bodies, TreeSearch<D>& ts, const Candidate<D>& c,
                 const std::vector<int>& viewers, bool bridging, StepPlan<D>& plan) const;
  // tail_in()'s possible tails for candidate c, flagged in wanted; returns how many. wanted is
  // exact on the viewers' components of g (every vertex a tree from them visits) and may hold
  // stale flags elsewhere.
  int want_tails(const CsrGraph& g, const EdgeFacts<D>& facts, const Candidate<D>& c,
                 const std::vector<int>& viewers, double eta, std::vector<std::uint8_t>& wanted) const;
  // The components of facts.push, which trees of the push graph need: once per prepare().
  void push_labels(const EdgeFacts<D>& facts);
  // members[0] from facts.motion_label (prepare() calls it).
  void group_motion(const EdgeFacts<D>& facts, int components);
  static bool anchored(const StepView<D>& s, const PointGrid<D>& bodies, const Vec<D>& p,
                       int leaving, const std::vector<int>& viewers) {
    return anchor_for(s, bodies, p, leaving, viewers) != kNoAnchor;
  }
  // What links p to the team once `leaving` moved there: kNoAnchorNeeded (another viewer), the
  // first anchor in the grid's order (robots flagged in `moved` excluded), or kNoAnchor.
  static int anchor_for(const StepView<D>& s, const PointGrid<D>& bodies, const Vec<D>& p,
                        int leaving, const std::vector<int>& viewers,
                        std::span<const std::uint8_t> moved = {});
  // Whether robot k may be a tail (after prepare()): not a cut vertex (the first push), or the
  // later pushes' rule: unmoved, no earlier viewer or anchor, adjacent to no earlier tail in C0
  // and with a connected link there (link_ok, memoized per step).
  bool possible_tail(int k) {
    return maybe_tail[static_cast<std::size_t>(k)] && (later == nullptr || link_ok(k));
  }
  bool link_ok(int k);
  bool may_progress(const PlannerDef& def, const EdgeFacts<D>& facts, const Candidate<D>& c,
                    const std::vector<int>& viewers) const;
  // may_progress() for every possible viewer set of c (its simplex's robots not flagged in
  // `moved`): false means c makes no progress whatever feasible() finds.
  bool simplex_may_progress(const PlannerDef& def, const EdgeFacts<D>& facts, const Candidate<D>& c,
                            std::span<const std::uint8_t> moved) const;
  static bool spans_components(const EdgeFacts<D>& facts, const std::vector<int>& viewers);

  std::vector<double> hk;                   // [robot] heuristic value
  const GoalHeuristic<D>* hk_of = nullptr;  // the heuristic hk was computed with
  std::vector<double> comp_best;  // per motion component: best possible tail heuristic
  double best_any = 0;            // the largest of comp_best (-inf without components)
  std::vector<double> tail_hk;    // [robot] hk if it may be the tail (possible_tail), else -inf
  // [robot] possible_tail() but for the link test (a cheap first filter): computed by prepare().
  std::vector<std::uint8_t> maybe_tail;
  std::vector<int> push_label;       // components of facts.push, computed once a step needs them
  bool push_label_ok = false;
  // The robots of each component of the motion graph (index 0, by prepare()) and of the push
  // graph (1, by push_labels()), ascending within one (CSR: start per label, then robots): a
  // tree from some viewers visits only their components, so want_tails() flags those alone.
  std::array<std::vector<int>, 2> member_start, members;
  std::vector<int> member_fill;  // scratch of the grouping
  int anchor = kNoAnchorNeeded;  // of the last tail found (a one-robot path's anchor)
  // Whether a rejected candidate's reason is wanted (a recorded plan: explain). Without it a
  // candidate whose every viewer's move to the node is blocked is rejected without a tree.
  bool want_reason = true;
  // Set while a later push is planned (README, "Several pushes per step").
  const LaterPushContext* later = nullptr;
  std::vector<std::uint8_t> link_memo;  // [robot] 0 unknown, 1 link connected in memo_g0, 2 not
  CsrGraph memo_g0;                     // the g0 that link_memo describes
  std::vector<std::uint8_t> link_seen;  // scratch of link_connected
  std::vector<int> link_queue;
};

}  // namespace ripsnav::planner_detail
