#include "coordination/planner/planner.hpp"

#include <algorithm>
#include <chrono>
#include <limits>

#include <omp.h>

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
  const int want = beside_ != nullptr && beside_->load(std::memory_order_relaxed) ? std::max(1, threads_ - 1)
                                                                                 : threads_;
  if (want != threads_now_ && want > 0) omp_set_num_threads(threads_now_ = want);
}

template <int D>
Planner<D>::Planner(const PlannerDef& pdef, const RobotDef& rdef, Environment<D>& env)
    : pdef_(pdef), rdef_(rdef), env_(env) {}

template <int D>
void Planner<D>::sense(const View& s) {
  const int n = static_cast<int>(s.pos.size());
  facts_.detect_moves(s.pos);
  kept_.note_moves(facts_.moved_now, facts_.have_prev, facts_.origin);
  facts_.update_complex(s);
  lap(PlanPhase::Complex);
  kept_.bodies.build(s.pos, pdef_.R);
  facts_.sense_edges(s, kept_.bodies);
  lap(PlanPhase::Edges);
  const int components = later_ != nullptr ? facts_.build_later_graphs(n, *later_) : facts_.build_graphs(n);
  kept_.index_sensing(s.pos, facts_.sensing, s.robot.radius, pdef_.R);
  tails_.later = later_;
  tails_.prepare(s, facts_, components);
}

namespace {
// A tree search's result, found into its own plan, becomes the step's push.
template <int D>
void adopt(StepPlan<D>& plan, StepPlan<D>& found) {
  plan.status = found.status;
  plan.kind = found.kind;
  plan.key = found.key;
  plan.frontier = found.frontier;
  plan.simplex.swap(found.simplex);
  plan.viewers.swap(found.viewers);
  plan.tail = found.tail;
  plan.bridge = found.bridge;
  plan.path.swap(found.path);
  plan.moves.swap(found.moves);
}
}  // namespace

// Everything before a candidate's tree search, in stream order (it may update kept verdicts):
// None when the candidate needs a tree. The bridge pass skips the progress tests.
template <int D>
Reject Planner<D>::screen(const View& s, const CandidateStream& cands, const Candidate& c,
                          bool prune, std::vector<int>& viewers) {
  // A later push's viewers are robots that have not moved in the step.
  const std::span<const std::uint8_t> moved =
      later_ != nullptr ? std::span<const std::uint8_t>(later_->moved) : std::span<const std::uint8_t>();
  if (!moved.empty() && std::all_of(c.key.simplex.begin(), c.key.simplex.end(), [&](int v) {
        return v < 0 || moved[static_cast<std::size_t>(v)] != 0;
      }))
    return Reject::NotVisible;
  if (prune && !tails_.simplex_may_progress(pdef_, facts_, c, moved)) return Reject::NoProgress;
  Reject why;
  if (cands.merged())
    why = kept_.feasible_vertex(s, facts_.sensing, c, cands.last_list(), cands.last_index(), viewers, moved);
  else if (cands.flat())
    why = kept_.feasible_edge(s, facts_.sensing, c, static_cast<std::size_t>(cands.last_index()), viewers, moved);
  else why = kept_.feasible(s, facts_.sensing, c, viewers, nullptr, moved);
  if (why == Reject::None && !bridging_ && !tails_.may_progress(pdef_, facts_, c, viewers))
    why = Reject::NoProgress;
  return why;
}

template <int D>
bool Planner<D>::try_kind(const View& s, CandidateStream cands, bool record, StepPlan<D>& plan) {
  // Without records only the chosen candidate matters: a candidate that cannot progress is
  // rejected before feasible() (whose verdict would not change that), and once the stream's keys
  // reach the best tail of every component, all the rest are (counted as examined, as before).
  if (!record && !bridging_) return try_kind_batched(s, cands, plan);
  std::vector<int>& viewers = pending_[0].viewers;
  const ComponentCaps caps(this);
  int searched = 0;
  const auto finish = [&](bool found) {
    if (!bridging_) plan.candidates_examined += cands.skipped();
    return found;
  };
  for (Candidate c; cands.next(c);) {
    Reject why;
    if (!per_comp_ && searched >= cap_) {
      why = Reject::CapReached;
      cap_hit_ = true;
    } else {
      ++plan.candidates_examined;
      why = screen(s, cands, c, false, viewers);
      // The bridge pass looks only at candidates whose viewers lie in several motion components.
      if (bridging_ && (why != Reject::None || !tails_.spans_components(facts_, viewers))) {
        --plan.candidates_examined;
        continue;
      }
      if (why == Reject::None) {
        ++searched;
        if (per_comp_) charge_components(viewers);
        if (!bridging_) tails_.push_labels(facts_);
        why = tails_.find_tail(s, facts_, kept_.bodies, searches_[0], c, viewers, bridging_, plan);
        tails_.anchor = searches_[0].anchor;
      }
    }
    if (record) plan.records.push_back({c.key, c.kind, c.p, why});
    if (why == Reject::None) return finish(true);
    if (why == Reject::CapReached && !record) return finish(false);
  }
  return finish(false);
}

// A later push with PlannerDef::later_cap_per_component: each motion component of the unmoved
// robots gets cap_ tree searches per kind (a tree counts for every component of its viewers);
// a component that spent them counts as holding no tail, so the progress bounds pass over its
// candidates, and the search ends when no component with budget can beat the stream's key.
template <int D>
void Planner<D>::begin_component_caps() {
  per_comp_ = later_ != nullptr && pdef_.later_cap_per_component;
  if (!per_comp_) return;
  comp_saved_ = tails_.comp_best;
  saved_best_ = tails_.best_any;
  comp_trees_.assign(tails_.comp_best.size(), 0);
}

template <int D>
void Planner<D>::end_component_caps() {
  if (!per_comp_) return;
  tails_.comp_best.swap(comp_saved_);
  tails_.best_any = saved_best_;
  per_comp_ = false;
}

template <int D>
void Planner<D>::charge_components(const std::vector<int>& viewers) {
  bool spent = false;
  for (std::size_t i = 0; i < viewers.size(); ++i) {
    const int l = facts_.motion_label[static_cast<std::size_t>(viewers[i])];
    bool dup = false;
    for (std::size_t j = 0; j < i && !dup; ++j)
      dup = facts_.motion_label[static_cast<std::size_t>(viewers[j])] == l;
    if (dup) continue;
    if (++comp_trees_[static_cast<std::size_t>(l)] == cap_) {
      tails_.comp_best[static_cast<std::size_t>(l)] = -std::numeric_limits<double>::infinity();
      spent = true;
    }
  }
  if (!spent) return;
  cap_hit_ = true;
  tails_.best_any = -std::numeric_limits<double>::infinity();
  for (const double b : tails_.comp_best) tails_.best_any = std::max(tails_.best_any, b);
}

// try_kind() without records: the candidates are screened one by one in stream order, and those
// that need a tree wait in a batch (1, 2, then kMaxTrees, whatever the thread count) whose trees
// are searched at once, each with its own scratch; the batch is then committed in stream order,
// so the first candidate whose tree finds a tail wins, with the counts it would have alone.
// Candidates screened past the winner only leave kept verdicts, which hold for this
// configuration like any other.
template <int D>
bool Planner<D>::try_kind_batched(const View& s, CandidateStream& cands, StepPlan<D>& plan) {
  const ComponentCaps caps(this);
  int searched = 0, batch = 1, waiting = 0;
  log_.clear();  // per screened candidate: its batch slot (or -1) and the stream's skipped()
  const auto commit = [&]() {
    tails_.push_labels(facts_);
#pragma omp parallel for schedule(dynamic, 1) if (waiting > 1)
    for (int i = 0; i < waiting; ++i) {
      Pending& w = pending_[static_cast<std::size_t>(i)];
      w.found.trees_skipped = 0;
      w.why = tails_.find_tail(s, facts_, kept_.bodies, searches_[static_cast<std::size_t>(i)], w.c,
                               w.viewers, false, w.found);
    }
    for (const auto& [slot, skipped] : log_) {
      ++plan.candidates_examined;
      if (slot < 0) continue;
      ++searched;
      Pending& w = pending_[static_cast<std::size_t>(slot)];
      plan.trees_skipped += w.found.trees_skipped;
      if (w.why == Reject::None) {
        adopt(plan, w.found);
        tails_.anchor = searches_[static_cast<std::size_t>(slot)].anchor;
        plan.candidates_examined += skipped;
        return true;
      }
    }
    log_.clear();
    waiting = 0;
    batch = std::min(2 * batch, kMaxTrees);
    return false;
  };
  for (Candidate c; cands.next(c);) {
    if (!per_comp_ && searched + waiting >= cap_) {
      if (commit()) return true;
      cap_hit_ = true;
      plan.candidates_examined += cands.skipped();
      return false;
    }
    if (!(tails_.best_any > c.key.key + pdef_.eta)) {
      if (commit()) return true;
      plan.candidates_examined += 1 + static_cast<int>(cands.remaining()) + cands.skipped();
      return false;
    }
    Pending& w = pending_[static_cast<std::size_t>(waiting)];
    if (screen(s, cands, c, true, w.viewers) != Reject::None) {
      log_.push_back({-1, 0});
      continue;
    }
    w.c = c;
    if (per_comp_) charge_components(w.viewers);
    log_.push_back({waiting, cands.skipped()});
    if (++waiting == batch && commit()) return true;
  }
  if (commit()) return true;
  plan.candidates_examined += cands.skipped();
  return false;
}

template <int D>
bool Planner<D>::search(const View& s, bool record, bool may_bridge, StepPlan<D>& plan) {
  tails_.want_reason = record;
  candidates_.fence_candidates(s, facts_, cands_, plan.num_fences);
  lap(PlanPhase::Fences);
  // A recorded plan lists every candidate with its reason: no known-blocked one is passed over.
  const std::span<const std::uint8_t> moved =
      later_ != nullptr ? std::span<const std::uint8_t>(later_->moved) : std::span<const std::uint8_t>();
  const auto degenerate = [&](int k) {
    return candidates_.degenerate_candidates(s, facts_, k, kept_, !record, moved);
  };
  // The first push of a step may retry and bridge; a later push ends the step when it finds none.
  const bool first = may_bridge;
  may_bridge = may_bridge && pdef_.bridge_components && pdef_.tail == TailRule::Deepest &&
               tails_.comp_best.size() > 1;
  const bool may_retry = first && pdef_.retry_candidates > pdef_.max_candidates;
  cap_ = pdef_.max_candidates;
  // Kinds that stopped at the cap (bit 0 fence, bit 1 + (D-2-k) degenerate-k).
  unsigned capped = 0;
  const auto pass_kind = [&](CandidateStream cands, int bit) {
    cap_hit_ = false;
    const bool found = try_kind(s, std::move(cands), record, plan);
    if (cap_hit_) capped |= 1u << bit;
    return found;
  };
  if (pass_kind(CandidateStream(cands_), 0)) return true;
  for (int k = D - 2; k >= 0; --k)
    if (pass_kind(degenerate(k), 1 + (D - 2 - k))) return true;
  // Retry (README, "Candidate cap"): the pass would end the mission at a fixed point, but some
  // kind stopped at the cap with candidates left (in a crowd in front of a door every near one
  // can be push-blocked). The kinds that stopped are searched again with retry_candidates; a kind
  // that was searched to its end would reject the same candidates again.
  if (may_retry && capped != 0) {
    cap_ = pdef_.retry_candidates;
    plan.retried = true;
    if ((capped & 1u) != 0 && try_kind(s, CandidateStream(cands_), record, plan)) return true;
    for (int k = D - 2; k >= 0; --k)
      if ((capped & (1u << (1 + (D - 2 - k)))) != 0 && try_kind(s, degenerate(k), record, plan)) return true;
    cap_ = pdef_.max_candidates;
  }
  // Bridge (README, "Bridge"): no candidate makes progress, but the motion-clear graph has several
  // components, so some robots can never be reached by a push. A candidate whose viewers lie in
  // two or more of them joins them: its node keeps swept-clear, body-free lines to those viewers.
  // The tail is a leaf of a motion-clear tree (not a cut vertex of the sensing graph, as always)
  // and needs no progress; afterwards those components are one and pushes can reach their robots.
  // It comes before the passage pass: stranded robots are joined first (progress on passage
  // points would only carry the rest of the team away from them).
  if (may_bridge) {
    bridging_ = true;
    bool found = try_kind(s, CandidateStream(cands_), record, plan);
    for (int k = D - 2; k >= 0 && !found; --k) found = try_kind(s, degenerate(k), record, plan);
    bridging_ = false;
    if (found) return true;
  }
  // Passage (README, "Passage"): still a fixed point, after the bridge if any. In a corridor 3r
  // wide no point at exactly R - delta from a robot is in its sight, but nearer points of its
  // geodesic path are: each robot proposes those, with the larger cap, through the same tests
  // and total order.
  if (first && pdef_.passage_candidates) {
    plan.passage = true;
    cap_ = std::max(pdef_.max_candidates, pdef_.retry_candidates);
    candidates_.passage_candidates(s, passage_);
    kept_.relay = pdef_.passage_relay;
    const bool found = try_kind(s, CandidateStream(passage_), record, plan);
    kept_.relay = false;
    cap_ = pdef_.max_candidates;
    if (found) return true;
  }
  return false;
}

template <int D>
StepPlan<D> Planner<D>::plan(std::span<const Vec<D>> pos, bool record) {
  RIPSNAV_ASSERT(h_ != nullptr, "planner needs a heuristic");
  StepPlan<D> plan;
  const View s{pdef_, rdef_, env_, *h_, pos};
  lap_plan_ = &plan;
  lap_t_ = std::chrono::steady_clock::now();
  threads_ = threads_now_ = omp_get_max_threads();
  lap(PlanPhase::Complex);  // nothing timed yet: fits the thread count
  later_ = nullptr;
  anchors_.clear();
  sense(s);
  plan.comm_components = facts_.comm_components;
  plan.sensing_components = facts_.sensing_components;
  plan.motion_components = static_cast<int>(tails_.comp_best.size());
  if (record) {
    plan.component_best = tails_.comp_best;
    plan.component_size.assign(tails_.comp_best.size(), 0);
    for (const int l : facts_.motion_label) ++plan.component_size[static_cast<std::size_t>(l)];
    plan.motion_label = facts_.motion_label;
    for (const auto& e : facts_.sens_edges)
      if (plan.motion_label[static_cast<std::size_t>(e[0])] != plan.motion_label[static_cast<std::size_t>(e[1])])
        plan.split_edges.push_back(e);
  }
  lap(PlanPhase::Graphs);
  if (!search(s, record, true, plan)) {
    plan.status = PlanStatus::FixedPoint;
  } else {
    anchors_.push_back(tails_.anchor);
    // A bridge step has one push; the naive tail rule (the thesis's counterexample) too.
    if (pdef_.max_pushes != 1 && !plan.bridge && pdef_.tail == TailRule::Deepest) {
      lap(PlanPhase::Search);
      later_pushes(pos, record, plan);
    }
  }
  lap(PlanPhase::Search);
  lap_plan_ = nullptr;
  if (threads_now_ != threads_) omp_set_num_threads(threads_now_ = threads_);
  return plan;
}

template <int D>
bool Planner<D>::later_push(const View& s, const LaterPushContext& ctx, bool record,
                            StepPlan<D>& q) {
  later_ = &ctx;
  sense(s);
  lap(PlanPhase::Graphs);
  const bool found = search(s, record, false, q);
  lap(PlanPhase::Search);
  later_ = nullptr;
  tails_.later = nullptr;
  if (!found) q.status = PlanStatus::FixedPoint;
  return found;
}

// The earlier pushes' moves applied one after another give C_{j-1}; the edge facts follow it
// incrementally (only the last push's robots moved), so after the step they describe the last
// configuration planned on, and the next step's plan() starts from there.
template <int D>
void Planner<D>::later_pushes(std::span<const Vec<D>> pos, bool record, StepPlan<D>& plan) {
  const int n = static_cast<int>(pos.size());
  ctx_.start(n, facts_.sensing);  // C0's sensing graph: build_graphs() left it there
  ctx_.add(plan.path, plan.viewers, anchors_.front());
  tails_.begin_later(ctx_.g0);
  cur_.assign(pos.begin(), pos.end());
  for (const Move<D>& mv : plan.moves) cur_[static_cast<std::size_t>(mv.robot)] = mv.to;
  StepPlan<D>& q = scratch_;
  while (pdef_.max_pushes == 0 || ctx_.push < pdef_.max_pushes) {
    q.status = PlanStatus::FixedPoint;
    q.moves.clear();
    q.records.clear();
    q.candidates_examined = 0;
    q.trees_skipped = 0;
    const View s{pdef_, rdef_, env_, *h_, cur_};
    const bool found = later_push(s, ctx_, record, q);
    plan.candidates_examined += q.candidates_examined;
    plan.trees_skipped += q.trees_skipped;
    for (CandidateRecord<D>& rec : q.records) {
      rec.push = ctx_.push;
      plan.records.push_back(rec);
    }
    if (!found) break;
    plan.later.push_back({q.kind, q.key, q.frontier, q.simplex, q.viewers, q.tail, q.path});
    for (Move<D> mv : q.moves) {
      mv.push = ctx_.push;
      plan.moves.push_back(mv);
      cur_[static_cast<std::size_t>(mv.robot)] = mv.to;
    }
    anchors_.push_back(tails_.anchor);
    ctx_.add(q.path, q.viewers, tails_.anchor);
  }
}

template <int D>
StepPlan<D> Planner<D>::plan_push(std::span<const Vec<D>> pos, const LaterPushContext& ctx,
                                  bool record) {
  RIPSNAV_ASSERT(h_ != nullptr, "planner needs a heuristic");
  RIPSNAV_ASSERT(ctx.moved.size() == pos.size(), "the context is for another team");
  StepPlan<D> q;
  lap_plan_ = &q;
  lap_t_ = std::chrono::steady_clock::now();
  threads_ = threads_now_ = omp_get_max_threads();
  anchors_.clear();
  tails_.begin_later(ctx.g0);
  const View s{pdef_, rdef_, env_, *h_, pos};
  if (later_push(s, ctx, record, q)) {
    anchors_.push_back(tails_.anchor);
    for (Move<D>& mv : q.moves) mv.push = ctx.push;
  }
  for (CandidateRecord<D>& rec : q.records) rec.push = ctx.push;
  lap_plan_ = nullptr;
  if (threads_now_ != threads_) omp_set_num_threads(threads_now_ = threads_);
  return q;
}

template class Planner<2>;
template class Planner<3>;

}  // namespace ripsnav
