#include "coordination/planner/planner.hpp"

#include <chrono>

#include "geometry/assert.hpp"

namespace ripsnav {

// to_string(FrontierKind), to_string(Reject): plan_names.cpp (planner-free, for ripsnav::mission).

template <int D>
void Planner<D>::lap(PlanPhase p) {
  const auto now = std::chrono::steady_clock::now();
  if (lap_plan_ != nullptr)
    lap_plan_->phase_ms[static_cast<std::size_t>(p)] +=
        std::chrono::duration<double, std::milli>(now - lap_t_).count();
  lap_t_ = now;
}

template <int D>
Planner<D>::Planner(const PlannerDef& pdef, const RobotDef& rdef, Environment<D>& env)
    : pdef_(pdef), rdef_(rdef), env_(env) {}

template <int D>
void Planner<D>::sense(const View& s) {
  const int n = static_cast<int>(s.pos.size());
  facts_.detect_moves(s.pos);
  kept_.note_moves(facts_.moved_now, facts_.have_prev);
  facts_.update_complex(s);
  lap(PlanPhase::Complex);
  kept_.bodies.build(s.pos, pdef_.R);
  facts_.sense_edges(s, kept_.bodies);
  lap(PlanPhase::Edges);
  const int components = facts_.build_graphs(n);
  tails_.prepare(s, facts_, components);
  push_.reset(static_cast<std::size_t>(n));
}

template <int D>
bool Planner<D>::try_kind(const View& s, CandidateStream cands, bool record, StepPlan<D>& plan) {
  std::vector<int> viewers;
  int searched = 0;
  const auto finish = [&](bool found) {
    if (!bridging_) plan.candidates_examined += cands.skipped();
    return found;
  };
  for (Candidate c; cands.next(c);) {
    Reject why;
    if (searched >= pdef_.max_candidates) {
      why = Reject::CapReached;
    } else {
      ++plan.candidates_examined;
      why = cands.merged() ? kept_.feasible_vertex(s, facts_.sensing, c, cands.last_list(),
                                                   cands.last_index(), viewers)
                           : kept_.feasible(s, facts_.sensing, c, viewers);
      // The bridge pass looks only at candidates whose viewers lie in several motion components.
      if (bridging_ && (why != Reject::None || !tails_.spans_components(facts_, viewers))) {
        --plan.candidates_examined;
        continue;
      }
      if (why == Reject::None && !bridging_ && !tails_.may_progress(pdef_, facts_, c, viewers))
        why = Reject::NoProgress;
      if (why == Reject::None) {
        ++searched;
        why = tails_.find_tail(s, facts_, kept_.bodies, push_, c, viewers, bridging_, plan);
      }
    }
    if (record) plan.records.push_back({c.key, c.kind, c.p, why});
    if (why == Reject::None) return finish(true);
    if (why == Reject::CapReached && !record) return finish(false);
  }
  return finish(false);
}

template <int D>
StepPlan<D> Planner<D>::plan(std::span<const Vec<D>> pos, bool record) {
  RIPSNAV_ASSERT(h_ != nullptr, "planner needs a heuristic");
  StepPlan<D> plan;
  const View s{pdef_, rdef_, env_, *h_, pos};
  lap_plan_ = &plan;
  lap_t_ = std::chrono::steady_clock::now();
  sense(s);
  plan.comm_components =
      count_components(static_cast<int>(pos.size()), facts_.cx.edges(), facts_.labels);
  plan.sensing_components = connected_components(facts_.sensing, facts_.labels);
  plan.motion_components = static_cast<int>(tails_.comp_best.size());
  if (record) {
    plan.component_best = tails_.comp_best;
    plan.component_size.assign(tails_.comp_best.size(), 0);
    for (const int l : facts_.motion_label) ++plan.component_size[static_cast<std::size_t>(l)];
  }
  lap(PlanPhase::Graphs);
  std::vector<Candidate> cands;
  candidates_.fence_candidates(s, facts_, cands, plan.num_fences);
  lap(PlanPhase::Fences);
  const auto done = [&] {
    lap(PlanPhase::Search);
    lap_plan_ = nullptr;
  };
  // A recorded plan lists every candidate with its reason: no known-blocked one is passed over.
  const auto degenerate = [&](int k) {
    return candidates_.degenerate_candidates(s, facts_, k, cands, kept_, !record);
  };
  const bool may_bridge =
      pdef_.bridge_components && pdef_.tail == TailRule::Deepest && tails_.comp_best.size() > 1;
  std::vector<Candidate> fence_cands;
  if (may_bridge) fence_cands = cands;
  if (try_kind(s, CandidateStream(cands), record, plan)) return done(), plan;
  for (int k = D - 2; k >= 0; --k)
    if (try_kind(s, degenerate(k), record, plan)) return done(), plan;
  // Bridge (README, "Bridge"): no candidate makes progress, but the motion-clear graph has several
  // components, so some robots can never be reached by a push. A candidate whose viewers lie in
  // two or more of them joins them: its node keeps swept-clear, body-free lines to those viewers.
  // The tail is a leaf of a motion-clear tree (not a cut vertex of the sensing graph, as always)
  // and needs no progress; afterwards those components are one and pushes can reach their robots.
  if (may_bridge) {
    bridging_ = true;
    bool found = try_kind(s, CandidateStream(fence_cands), record, plan);
    for (int k = D - 2; k >= 0 && !found; --k) found = try_kind(s, degenerate(k), record, plan);
    bridging_ = false;
    if (found) return done(), plan;
  }
  plan.status = PlanStatus::FixedPoint;
  done();
  return plan;
}

template class Planner<2>;
template class Planner<3>;

}  // namespace ripsnav
