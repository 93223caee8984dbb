// One centralized planning step (thesis Ch. 4 with the project's fixes):
//  sense -> frontier candidates (fence, then degenerate k = d-2 .. 0) -> for each candidate in the
//  total order: feasibility, BFS hop tree of the extended motion-clear graph, first qualifying
//  leaf as tail -> sequential push checked for bodies of radius r. When nothing progresses and the
//  motion-clear graph has several components, a bridge pass (README, "Bridge") tries candidates
//  whose viewers lie in two or more of them, without the progress test.
//  With PlannerDef::max_pushes != 1 a step that is no bridge gets later pushes, each planned the
//  same way on the positions the earlier ones leave, from robots that have not moved in the step
//  and with the local tail rule of LaterPushContext (README, "Several pushes per step").
#pragma once
#include <array>
#include <chrono>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "geometry/point_grid.hpp"
#include "coordination/mission/defs.hpp"
#include "coordination/mission/environment.hpp"
#include "coordination/mission/heuristic.hpp"
#include "coordination/mission/step_plan.hpp"
#include "coordination/planner/candidates.hpp"
#include "coordination/planner/edge_facts.hpp"
#include "coordination/planner/feasibility.hpp"
#include "coordination/planner/later_push.hpp"
#include "coordination/planner/push.hpp"
#include "coordination/planner/step_view.hpp"
#include "coordination/planner/tails.hpp"
#include "topology/degenerate.hpp"
#include "coordination/mission/move.hpp"
#include "topology/fences.hpp"
#include "topology/graph.hpp"
#include "topology/order.hpp"
#include "topology/rips.hpp"

namespace ripsnav {

// The phases' code and state: coordination/planner/{edge_facts, candidates, feasibility, tails,
// push}; plan() runs them in that order and passes each what it needs from the others.
template <int D>
class Planner final : public StepPlanner<D> {
 public:
  Planner(const PlannerDef& pdef, const RobotDef& rdef, Environment<D>& env);
  void set_heuristic(const GoalHeuristic<D>* h) override {
    h_ = h;
    tails_.hk_of = nullptr;  // recompute every robot's value next step
    candidates_.deg_of = nullptr;
    candidates_.prev_keys.clear();  // fence keys too
  }

  // Plans one step on `pos`. With record, every examined candidate is kept with its reason
  // (CandidateRecord::push says for which push). With def.max_pushes != 1 the first push is
  // followed by later ones (plan_push below) until none qualifies or max_pushes is reached.
  StepPlan<D> plan(std::span<const Vec<D>> pos, bool record = false) override;
  // Checked at every phase boundary: while *busy, the parallel loops use one thread fewer.
  void share_cores_with(const std::atomic<bool>* busy) override { beside_ = busy; }
  // Push ctx.push of a step, planned on pos = C_{ctx.push - 1}, the positions the earlier pushes
  // leave (README, "Several pushes per step"): today's rules recomputed on pos, restricted by
  // ctx, never the bridge pass. The push is in the returned plan's first-push fields (status
  // Moved) and its moves carry Move::push = ctx.push. plan() decides each later push exactly so;
  // a fresh planner given pos and ctx decides the same (tested).
  StepPlan<D> plan_push(std::span<const Vec<D>> pos, const LaterPushContext& ctx,
                        bool record = false);
  // Per push of the last plan() (plan_push: its one push), the robot that anchors its node when
  // the head moved alone and no other viewer links the node (Tails::anchor_for), else -1.
  const std::vector<int>& anchors() const { return anchors_; }

  const RipsComplex<D>& complex() const { return facts_.cx; }
  const std::vector<std::array<int, 2>>& sensing_edges() const { return facts_.sens_edges; }
  const std::vector<std::array<int, 2>>& motion_edges() const { return facts_.motion_edges; }
  const std::vector<std::array<int, 2>>& push_edges() const { return facts_.push_edges; }

 private:
  using Candidate = planner_detail::Candidate<D>;
  using CandidateStream = planner_detail::CandidateStream<D>;
  using View = planner_detail::StepView<D>;
  // Edge facts and graphs (a later push's with later_ set), then what the later phases keep.
  void sense(const View& s);
  // Adds the time since the last lap to the current plan's phase p, and fits the thread count
  // to share_cores_with().
  void lap(PlanPhase p);
  // Candidates of every kind in order (with may_bridge, then the bridge pass) until one yields a
  // tail: fills plan's first-push fields.
  bool search(const View& s, bool record, bool may_bridge, StepPlan<D>& plan);
  bool try_kind(const View& s, CandidateStream cands, bool record, StepPlan<D>& plan);
  bool try_kind_batched(const View& s, CandidateStream& cands, StepPlan<D>& plan);
  Reject screen(const View& s, const CandidateStream& cands, const Candidate& c, bool prune,
                std::vector<int>& viewers);
  // One later push on s.pos with later_ = &ctx, into q.
  bool later_push(const View& s, const LaterPushContext& ctx, bool record, StepPlan<D>& q);
  // Pushes 1, 2, ... after plan's first, appended to plan.later and plan.moves.
  void later_pushes(std::span<const Vec<D>> pos, bool record, StepPlan<D>& plan);

  // Later pushes: the candidate cap per motion component of the unmoved robots (PlannerDef::
  // later_cap_per_component): a component that spent it counts as holding no tail.
  void begin_component_caps();
  void end_component_caps();
  void charge_components(const std::vector<int>& viewers);
  struct ComponentCaps {  // one kind's search: comp_best is restored however it ends
    explicit ComponentCaps(Planner* p) : planner(p) { planner->begin_component_caps(); }
    ~ComponentCaps() { planner->end_component_caps(); }
    ComponentCaps(const ComponentCaps&) = delete;
    ComponentCaps& operator=(const ComponentCaps&) = delete;
    Planner* planner;
  };
  bool per_comp_ = false;
  std::vector<int> comp_trees_;
  std::vector<double> comp_saved_;
  double saved_best_ = 0;

  PlannerDef pdef_;
  RobotDef rdef_;
  Environment<D>& env_;
  const GoalHeuristic<D>* h_ = nullptr;

  // Per-step state of each phase, reused across steps.
  planner_detail::EdgeFacts<D> facts_;
  planner_detail::Candidates<D> candidates_;
  planner_detail::Feasibility<D> kept_;
  planner_detail::Tails<D> tails_;
  // The tree searches of try_kind_batched(), at most kMaxTrees at once: each candidate's
  // viewers, verdict and push, and each search's scratch (slot 0 also serves try_kind()).
  static constexpr int kMaxTrees = 4;
  struct Pending {
    Candidate c;
    std::vector<int> viewers;
    Reject why = Reject::None;
    StepPlan<D> found;
  };
  std::array<Pending, kMaxTrees> pending_;
  std::array<planner_detail::TreeSearch<D>, kMaxTrees> searches_;
  std::vector<std::pair<int, int>> log_;
  bool bridging_ = false;  // the bridge pass of plan(): no progress test, motion-clear trees only
  // The current pass's tree-search cap, and whether a kind stopped at it with candidates left.
  int cap_ = 0;
  bool cap_hit_ = false;
  const LaterPushContext* later_ = nullptr;  // while a later push is planned
  LaterPushContext ctx_;    // plan()'s later pushes
  std::vector<Vec<D>> cur_;  // C_{j-1}: the step's positions after the earlier pushes
  StepPlan<D> scratch_;      // a later push, before it joins the step's plan
  std::vector<int> anchors_;
  planner_detail::OrderedOnDemand<D> cands_;  // this search's fence candidates (every pass streams them)
  std::vector<Candidate> passage_;  // the passage pass's candidates
  StepPlan<D>* lap_plan_ = nullptr;
  std::chrono::steady_clock::time_point lap_t_;
  const std::atomic<bool>* beside_ = nullptr;
  int threads_ = 0, threads_now_ = 0;  // OpenMP threads at plan()'s start, and in use now
};

}  // namespace ripsnav
