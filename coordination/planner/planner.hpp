// One centralized planning step (thesis Ch. 4 with the project's fixes):
//  sense -> frontier candidates (fence, then degenerate k = d-2 .. 0) -> for each candidate in the
//  total order: feasibility, BFS hop tree of the extended motion-clear graph, first qualifying
//  leaf as tail -> sequential push checked for bodies of radius r. When nothing progresses and the
//  motion-clear graph has several components, a bridge pass (README, "Bridge") tries candidates
//  whose viewers lie in two or more of them, without the progress test.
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
#include "topology/degenerate.hpp"
#include "coordination/mission/move.hpp"
#include "topology/fences.hpp"
#include "topology/graph.hpp"
#include "topology/order.hpp"
#include "topology/rips.hpp"

namespace ripsnav {

template <int D>
class Planner final : public StepPlanner<D> {
 public:
  Planner(const PlannerDef& pdef, const RobotDef& rdef, Environment<D>& env);
  void set_heuristic(const GoalHeuristic<D>* h) override {
    h_ = h;
    hk_of_ = nullptr;  // recompute every robot's value next step
    deg_of_ = nullptr;
  }

  // Plans one step on `pos`. With record, every examined candidate is kept with its reason.
  StepPlan<D> plan(std::span<const Vec<D>> pos, bool record = false) override;

  const RipsComplex<D>& complex() const { return cx_; }
  const std::vector<std::array<int, 2>>& sensing_edges() const { return sens_edges_; }
  const std::vector<std::array<int, 2>>& motion_edges() const { return motion_edges_; }
  const std::vector<std::array<int, 2>>& push_edges() const { return push_edges_; }

 private:
  struct Candidate {
    CandidateKey key;
    FrontierKind kind;
    Vec<D> p;
  };
  // One kind's candidates in key order: a sorted list, or a k-way merge of per-robot sorted lists
  // (vertex candidates: 44 per robot, so sorting all 440,000 at 10k robots cost more than the few
  // thousand a step examines).
  class CandidateStream {
   public:
    explicit CandidateStream(const std::vector<Candidate>& list) : list_(&list) {}
    // With `skip_known`, entries whose kept verdict is an obstacle or an unmoved body are passed
    // over without a heap visit (counted in skipped()): they would be rejected in their turn.
    CandidateStream(const std::vector<std::vector<DegenerateFrontierCandidate<D>>>& lists,
                    FrontierKind kind, const Planner* skip_known = nullptr);
    bool next(Candidate& c);
    // The robot and index in its list of the candidate next() gave (merged streams only).
    bool merged() const { return lists_ != nullptr; }
    int last_list() const { return last_list_; }
    int last_index() const { return last_index_; }
    int skipped() const { return skipped_; }

   private:
    struct Head {
      CandidateKey key;
      int list, index;
    };
    const std::vector<Candidate>* list_ = nullptr;
    std::size_t at_ = 0;
    const std::vector<std::vector<DegenerateFrontierCandidate<D>>>* lists_ = nullptr;
    FrontierKind kind_ = FrontierKind::Degenerate0;
    std::vector<Head> heap_;
    int last_list_ = -1, last_index_ = -1;
    const Planner* skip_ = nullptr;
    int skipped_ = 0;
    int first_open(int list, int from);  // first index >= from not skipped (size if none)
  };
  bool known_blocked(int list, int index) const;
  bool unmoved_since(int v, std::uint32_t made) const;
  // Why a vertex candidate was infeasible, and what made it so: Obstacle (static), BodyOverlap
  // (body a), CutsSensingEdge (edge a-b). In a gathered band most of the 440,000 vertex
  // candidates are infeasible for a body or an edge that has not moved since.
  struct Blocked {
    Reject reason = Reject::None;
    int a = -1, b = -1;
    std::uint32_t made = 0;  // plan number it was decided in
  };
  void sense(std::span<const Vec<D>> pos);
  void lap(PlanPhase p);  // adds the time since the last lap to the current plan's phase p
  void detect_moves(std::span<const Vec<D>> pos);
  void mark_dirty();
  void classify_edges(std::span<const Vec<D>> pos);
  void fence_candidates(std::span<const Vec<D>> pos, std::vector<Candidate>& out, int& nf);
  // k >= 1: fills out and streams it; k == 0: streams the per-robot vertex candidates.
  CandidateStream degenerate_candidates(std::span<const Vec<D>> pos, int k, std::vector<Candidate>& out);
  void vertex_degenerate(std::span<const Vec<D>> pos, const PointKeyFn<D>& key, double half);
  Reject feasible(std::span<const Vec<D>> pos, const Candidate& c, std::vector<int>& viewers,
                  Blocked* by = nullptr) const;
  Reject feasible_vertex(std::span<const Vec<D>> pos, const Candidate& c, int list, int index,
                         std::vector<int>& viewers);
  Reject find_tail(std::span<const Vec<D>> pos, const Candidate& c, const std::vector<int>& viewers,
                   StepPlan<D>& plan);
  Reject tail_in(const CsrGraph& g, std::span<const Vec<D>> pos, const Candidate& c,
                 const std::vector<int>& viewers, StepPlan<D>& plan);
  bool push_clear(std::span<const Vec<D>> pos, const std::vector<int>& path, const Vec<D>& f,
                  std::vector<Move<D>>& moves);
  bool anchored(std::span<const Vec<D>> pos, const Vec<D>& p, int leaving,
                const std::vector<int>& viewers) const;
  bool may_progress(const Candidate& c, const std::vector<int>& viewers) const;
  bool try_kind(std::span<const Vec<D>> pos, CandidateStream cands, bool record, StepPlan<D>& plan);
  bool spans_components(const std::vector<int>& viewers) const;

  PlannerDef pdef_;
  RobotDef rdef_;
  Environment<D>& env_;
  const GoalHeuristic<D>* h_ = nullptr;

  // Per-step state, reused across steps.
  RipsComplex<D> cx_;
  std::vector<std::uint8_t> los_;
  std::vector<std::array<int, 2>> sens_edges_, motion_edges_, push_edges_;
  // push_: motion-clear edges that also keep 2r from every other body at the current positions;
  // trees from it rarely need a push rejected (tried first, then motion_).
  CsrGraph sensing_, motion_, push_;
  std::vector<std::uint8_t> is_cut_;
  std::vector<int> labels_, motion_label_;
  std::vector<double> comp_best_;  // per motion component: best possible tail heuristic
  std::vector<double> hk_;
  const GoalHeuristic<D>* hk_of_ = nullptr;  // the heuristic hk_ was computed with
  // Vertex degenerate candidates per robot, and the position and heuristic they were made for.
  std::vector<std::vector<DegenerateFrontierCandidate<D>>> deg_cache_;
  std::vector<std::vector<Blocked>> deg_blocked_;  // per cached candidate
  std::vector<std::uint32_t> last_moved_;          // [robot] plan number it was last seen moved
  std::uint32_t plan_no_ = 0;
  bool skip_known_ = true;
  std::vector<Vec<D>> deg_pos_;
  const GoalHeuristic<D>* deg_of_ = nullptr;
  PointGrid<D> bodies_;
  HopTree tree_;
  std::vector<std::uint8_t> wanted_;  // possible tails of the candidate being searched
  std::vector<int> push_label_;       // components of push_, computed once a step needs them
  bool push_label_ok_ = false;
  std::vector<int> leaves_;
  std::vector<std::uint8_t> moved_;
  bool bridging_ = false;  // the bridge pass of plan(): no progress test, motion-clear trees only
  // Last step's edges and their facts (bit 0 sight, 1 swept-clear, 2 push-clear), reused for
  // edges that nothing moved near (sense()).
  std::vector<Vec<D>> prev_pos_, changed_pts_;
  std::vector<std::array<int, 2>> prev_edges_, todo_edges_;
  std::vector<std::uint8_t> prev_flags_, flags_, reuse_, moved_now_, dirty_;
  std::vector<Fence<D>> prev_fences_;  // this step's fences once fence_candidates ran
  bool have_prev_ = false;
  StepPlan<D>* lap_plan_ = nullptr;
  std::chrono::steady_clock::time_point lap_t_;
  std::size_t num_moved_ = 0;
  std::vector<std::int64_t> prev_index_, todo_;
  PointGrid<D> changed_;
};

}  // namespace ripsnav
