#include "coordination/planner/planner.hpp"

#include <algorithm>
#include <chrono>
#include <limits>
#include <numeric>

#include "geometry/assert.hpp"
#include "geometry/predicates.hpp"
#include "geometry/virtual_node.hpp"
#include "topology/degenerate.hpp"
#include "topology/fences.hpp"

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

// Incremental edge facts. Only the robots on last step's path moved, so most edges keep their
// line of sight, swept clearance and 2r body clearance. An edge's facts are reused when neither
// endpoint moved and no moved robot (old or new centre) lies within kNearChanged * r of it: line
// of sight depends only on bodies within r of the segment (exact rule in geometry/sensing.hpp),
// the push rule only on bodies within 2r, swept clearance only on the endpoints. The nearness
// test is plain double arithmetic with a whole r of slack, so it can only recompute too much.
// Decisions are therefore identical to recomputing everything (tested).
namespace {
constexpr double kNearChanged = 3.0;
// Below these sizes a parallel region costs more than it saves (and oversubscribed machines,
// e.g. parallel benchmark jobs, pay for every thread wake-up).
constexpr std::size_t kParallelEdges = 8192, kParallelChecks = 256;
constexpr std::uint8_t kLos = 1, kClear = 2, kPush = 4;

template <int D>
double segment_distance2(const Vec<D>& p, const Vec<D>& a, const Vec<D>& b) {
  const Vec<D> e = b - a;
  const double ee = e.squaredNorm();
  double t = ee > 0 ? (p - a).dot(e) / ee : 0.0;
  t = std::clamp(t, 0.0, 1.0);
  return (p - (a + t * e)).squaredNorm();
}
}  // namespace

template <int D>
void Planner<D>::detect_moves(std::span<const Vec<D>> pos) {
  const std::size_t n = pos.size();
  have_prev_ = prev_pos_.size() == n && cx_.num_vertices() == static_cast<int>(n);
  moved_now_.assign(n, have_prev_ ? 0 : 1);
  ++plan_no_;
  if (!have_prev_) last_moved_.assign(n, plan_no_);
  changed_pts_.clear();
  num_moved_ = have_prev_ ? 0 : n;
  if (!have_prev_) return;
  for (std::size_t i = 0; i < n; ++i) {
    if (pos[i] == prev_pos_[i]) continue;
    moved_now_[i] = 1;
    last_moved_[i] = plan_no_;
    ++num_moved_;
    changed_pts_.push_back(prev_pos_[i]);
    changed_pts_.push_back(pos[i]);
  }
}

// dirty_: moved robots and their neighbours before and after the move (prev_edges_ / the new
// complex). Everything about an edge or ridge with no dirty vertex is unchanged.
template <int D>
void Planner<D>::mark_dirty() {
  dirty_ = moved_now_;
  if (!have_prev_) return;
  const auto spread = [&](const std::vector<std::array<int, 2>>& edges) {
    for (const auto& e : edges) {
      if (moved_now_[static_cast<std::size_t>(e[0])]) dirty_[static_cast<std::size_t>(e[1])] = 1;
      if (moved_now_[static_cast<std::size_t>(e[1])]) dirty_[static_cast<std::size_t>(e[0])] = 1;
    }
  };
  spread(prev_edges_);
  spread(cx_.edges());
}

template <int D>
void Planner<D>::classify_edges(std::span<const Vec<D>> pos) {
  const auto& edges = cx_.edges();
  const std::size_t m = edges.size();
  const double near = kNearChanged * rdef_.radius;
  // A changed point within near of a segment of length <= R is within R of an endpoint when
  // near <= R * sqrt(3) / 2 (with slack here), so it is that endpoint's neighbour: edges with no
  // dirty endpoint need no geometric test.
  const bool dirty_filter = near < 0.8 * pdef_.R;
  changed_.build(changed_pts_, std::max(near, pdef_.R));
  // prev_index_[e]: the same edge last step (both endpoints fixed), else -1.
  prev_index_.assign(m, -1);
  std::size_t q = 0;
  for (std::size_t e = 0; e < m && have_prev_; ++e) {
    const auto& ed = edges[e];
    if (moved_now_[static_cast<std::size_t>(ed[0])] || moved_now_[static_cast<std::size_t>(ed[1])]) continue;
    while (q < prev_edges_.size() && prev_edges_[q] < ed) ++q;
    if (q < prev_edges_.size() && prev_edges_[q] == ed) prev_index_[e] = static_cast<std::int64_t>(q);
  }
  // reuse_[e]: 2 = every fact, 1 = swept clearance only, 0 = nothing.
  reuse_.assign(m, 0);
  const double near2 = near * near;
#pragma omp parallel for schedule(dynamic, 1024) if (m > kParallelEdges)
  for (std::int64_t e = 0; e < static_cast<std::int64_t>(m); ++e) {
    const std::size_t k = static_cast<std::size_t>(e);
    if (prev_index_[k] < 0) continue;
    const int i = edges[k][0], j = edges[k][1];
    if (dirty_filter && !dirty_[static_cast<std::size_t>(i)] && !dirty_[static_cast<std::size_t>(j)]) {
      reuse_[k] = 2;
      continue;
    }
    const Vec<D>& a = pos[i];
    const Vec<D>& b = pos[j];
    const Vec<D> pad = Vec<D>::Constant(near);
    bool close = false;
    changed_.for_each_in_box(a.cwiseMin(b) - pad, a.cwiseMax(b) + pad, [&](int c) {
      if (!close && segment_distance2<D>(changed_pts_[static_cast<std::size_t>(c)], a, b) <= near2) close = true;
    });
    reuse_[k] = close ? 1 : 2;
  }
}

template <int D>
void Planner<D>::sense(std::span<const Vec<D>> pos) {
  const int n = static_cast<int>(pos.size());
  detect_moves(pos);
  // Incremental while few moved (a push moves one path); rebuilding is cheaper past that.
  if (have_prev_ && num_moved_ * 8 < pos.size()) cx_.update(pos, moved_now_);
  else cx_.rebuild(pos, pdef_.R);
  mark_dirty();
  lap(PlanPhase::Complex);
  const auto& edges = cx_.edges();
  const std::size_t m = edges.size();
  bodies_.build(pos, pdef_.R);
  classify_edges(pos);
  flags_.assign(m, 0);
  todo_.clear();
  todo_edges_.clear();
  for (std::size_t e = 0; e < m; ++e) {
    if (reuse_[e] == 2) {
      flags_[e] = prev_flags_[static_cast<std::size_t>(prev_index_[e])];
    } else {
      todo_.push_back(static_cast<std::int64_t>(e));
      todo_edges_.push_back(edges[e]);
    }
  }
  env_.sensing(pos, todo_edges_, los_);
  const double r2 = 2 * rdef_.radius;
  // Motion-clear (obstacles) and push-clear (2r from other bodies), per recomputed edge.
#pragma omp parallel for schedule(dynamic, 64) if (todo_.size() > kParallelChecks)
  for (std::int64_t t = 0; t < static_cast<std::int64_t>(todo_.size()); ++t) {
    const std::size_t k = static_cast<std::size_t>(todo_[static_cast<std::size_t>(t)]);
    if (!los_[static_cast<std::size_t>(t)]) continue;
    const auto& ed = edges[k];
    // Swept clearance was computed last step only if the edge had sight then (flags hold
    // kClear only under kLos): an edge that regains sight needs it computed.
    const std::uint8_t prev = reuse_[k] == 1 ? prev_flags_[static_cast<std::size_t>(prev_index_[k])] : 0;
    const bool clear = (prev & kLos) != 0 ? (prev & kClear) != 0
                                          : env_.swept_clear(pos[ed[0]], pos[ed[1]]);
    std::uint8_t f = kLos;
    if (clear) {
      f |= kClear;
      if (!bodies_.segment_near_body(pos[ed[0]], pos[ed[1]], r2, true, ed[0], ed[1])) f |= kPush;
    }
    flags_[k] = f;
  }
  sens_edges_.clear();
  motion_edges_.clear();
  push_edges_.clear();
  for (std::size_t e = 0; e < m; ++e) {
    if (flags_[e] & kLos) sens_edges_.push_back(edges[e]);
    if (flags_[e] & kClear) motion_edges_.push_back(edges[e]);
    if (flags_[e] & kPush) push_edges_.push_back(edges[e]);
  }
  prev_pos_.assign(pos.begin(), pos.end());
  prev_edges_.assign(edges.begin(), edges.end());
  prev_flags_.swap(flags_);
  lap(PlanPhase::Edges);
  sensing_.assign(n, sens_edges_);
  motion_.assign(n, motion_edges_);
  push_.assign(n, push_edges_);
  articulation_points(sensing_, is_cut_);
  // Heuristic values change only for robots that moved (or when the heuristic changed).
  const bool keep_h = have_prev_ && hk_.size() == static_cast<std::size_t>(n) && hk_of_ == h_;
  hk_.resize(static_cast<std::size_t>(n));
  hk_of_ = h_;
#pragma omp parallel for schedule(static) if (static_cast<std::size_t>(n) > kParallelEdges)
  for (int i = 0; i < n; ++i)
    if (!keep_h || moved_now_[static_cast<std::size_t>(i)]) hk_[static_cast<std::size_t>(i)] = h_->value(pos[i]);
  // Per motion-graph component, the largest heuristic value a tail could have (any robot for the
  // naive rule, non-cut robots otherwise): a candidate whose viewers' components cannot beat it
  // makes no progress, decided without a tree and without counting against the candidate cap.
  const int nc = connected_components(motion_, motion_label_);
  comp_best_.assign(static_cast<std::size_t>(nc), -std::numeric_limits<double>::infinity());
  for (int i = 0; i < n; ++i) {
    const auto k = static_cast<std::size_t>(i);
    if (pdef_.tail == TailRule::Deepest && is_cut_[k]) continue;
    double& b = comp_best_[static_cast<std::size_t>(motion_label_[k])];
    b = std::max(b, hk_[k]);
  }
  moved_.assign(static_cast<std::size_t>(n), 0);
  push_label_ok_ = false;
}

template <int D>
void Planner<D>::fence_candidates(std::span<const Vec<D>> pos, std::vector<Candidate>& out,
                                  int& nf) {
  std::vector<Fence<D>> fences =
      have_prev_ ? find_fences<D>(cx_, pos, pdef_.R, pdef_.delta, dirty_, prev_fences_)
                 : find_fences<D>(cx_, pos, pdef_.R, pdef_.delta);
  prev_fences_.swap(fences);
  const auto& fences_now = prev_fences_;
  nf = static_cast<int>(fences_now.size());
  out.clear();
  for (const auto& f : fences_now) {
    for (const Side side : {Side::Positive, Side::Negative}) {
      const bool outer = side == Side::Positive ? f.outer_positive : f.outer_negative;
      const VirtualNode<D>& vn = side == Side::Positive ? f.node_positive : f.node_negative;
      if (!outer || !vn.ok()) continue;
      Candidate c;
      c.kind = FrontierKind::Fence;
      c.p = vn.p;
      c.key.key = h_->value(vn.p);
      c.key.kind = 0;
      for (int d = 0; d < D; ++d) c.key.simplex[static_cast<std::size_t>(d)] = f.simplex[static_cast<std::size_t>(d)];
      c.key.side = static_cast<std::int8_t>(to_int(side));
      out.push_back(c);
    }
  }
  std::sort(out.begin(), out.end(), [](const Candidate& a, const Candidate& b) { return a.key < b.key; });
}

namespace {
// Heap order of the merge: the smallest key on top (the double first: most pairs differ there).
template <class H>
bool later(const H& a, const H& b) {
  if (a.key.key != b.key.key) return a.key.key > b.key.key;
  return b.key < a.key;
}
}  // namespace

template <int D>
Planner<D>::CandidateStream::CandidateStream(
    const std::vector<std::vector<DegenerateFrontierCandidate<D>>>& lists, FrontierKind kind,
    const Planner* skip_known)
    : lists_(&lists), kind_(kind), skip_(skip_known) {
  for (std::size_t l = 0; l < lists.size(); ++l) {
    const int i = first_open(static_cast<int>(l), 0);
    if (static_cast<std::size_t>(i) < lists[l].size())
      heap_.push_back({lists[l][static_cast<std::size_t>(i)].key, static_cast<int>(l), i});
  }
  std::make_heap(heap_.begin(), heap_.end(), later<Head>);
}

template <int D>
int Planner<D>::CandidateStream::first_open(int list, int from) {
  const auto size = static_cast<int>((*lists_)[static_cast<std::size_t>(list)].size());
  while (skip_ != nullptr && from < size && skip_->known_blocked(list, from)) {
    ++from;
    ++skipped_;
  }
  return from;
}

template <int D>
bool Planner<D>::unmoved_since(int v, std::uint32_t made) const {
  return last_moved_[static_cast<std::size_t>(v)] <= made;
}

// A kept verdict that stands without any test: an obstacle, or a body that has not moved.
template <int D>
bool Planner<D>::known_blocked(int list, int index) const {
  const Blocked& m = deg_blocked_[static_cast<std::size_t>(list)][static_cast<std::size_t>(index)];
  return m.reason == Reject::Obstacle || (m.reason == Reject::BodyOverlap && unmoved_since(m.a, m.made));
}

// Keys are a total order (CandidateKey ends in simplex and sample ids), so the merge yields
// exactly the order of sorting everything.
template <int D>
bool Planner<D>::CandidateStream::next(Candidate& c) {
  if (list_ != nullptr) {
    if (at_ == list_->size()) return false;
    c = (*list_)[at_++];
    return true;
  }
  if (heap_.empty()) return false;
  std::pop_heap(heap_.begin(), heap_.end(), later<Head>);
  Head& h = heap_.back();
  last_list_ = h.list;
  last_index_ = h.index;
  const auto& list = (*lists_)[static_cast<std::size_t>(h.list)];
  const auto& dc = list[static_cast<std::size_t>(h.index)];
  c = {dc.key, kind_, dc.p};
  h.index = first_open(h.list, h.index + 1);
  if (static_cast<std::size_t>(h.index) < list.size()) {
    h.key = list[static_cast<std::size_t>(h.index)].key;
    std::push_heap(heap_.begin(), heap_.end(), later<Head>);
  } else {
    heap_.pop_back();
  }
  return true;
}

template <int D>
typename Planner<D>::CandidateStream Planner<D>::degenerate_candidates(std::span<const Vec<D>> pos, int k,
                                                                        std::vector<Candidate>& out) {
  const GoalHeuristic<D>* h = h_;
  const PointKeyFn<D> key = [h](const Vec<D>& p) { return h->value(p); };
  const DescentDirectionFn<D> dir = [h, pos](std::span<const int> ids) {
    Vec<D> c = Vec<D>::Zero();
    for (const int i : ids) c += pos[static_cast<std::size_t>(i)];
    return h->descent(c / static_cast<double>(ids.size()));
  };
  // Rings: R - delta (the thesis's distance) and, with degenerate_short_ring, half of it; each ring
  // ahead along g and (degenerate_both_ways) along -g. Sample ids: +100 behind, +200 short ring.
  std::vector<DegenerateFrontierCandidate<D>> found;
  const double half = 0.5 * (pdef_.R + pdef_.delta);  // distance (R - delta) / 2 from the simplex
  if (k == 0) {
    vertex_degenerate(pos, key, half);
    return CandidateStream(deg_cache_, FrontierKind::Degenerate0, skip_known_ ? this : nullptr);
  } else {
    const auto add = [&](double delta, const DescentDirectionFn<D>& d, int offset) {
      auto more = ripsnav::degenerate_candidates<D>(cx_, pos, k, pdef_.R, delta, key, d);
      for (auto& dc : more) dc.key.sample += offset;
      const std::size_t mid = found.size();
      found.insert(found.end(), more.begin(), more.end());
      std::inplace_merge(found.begin(), found.begin() + static_cast<std::ptrdiff_t>(mid), found.end(),
                         [](const auto& a, const auto& b) { return a.key < b.key; });
    };
    const DescentDirectionFn<D> back = [&dir](std::span<const int> ids) { return Vec<D>(-dir(ids)); };
    add(pdef_.delta, dir, 0);
    if (pdef_.degenerate_both_ways) add(pdef_.delta, back, 100);
    if (pdef_.degenerate_short_ring) {
      add(half, dir, 200);
      if (pdef_.degenerate_both_ways) add(half, back, 300);
    }
  }
  out.clear();
  out.reserve(found.size());
  const FrontierKind kind = FrontierKind::Degenerate1;
  for (const auto& dc : found) out.push_back({dc.key, kind, dc.p});
  return CandidateStream(out);
}

// Vertex candidates depend only on the vertex's position and the heuristic (its value and its
// descent there): those of robots that did not move are kept from earlier steps (at 10k robots,
// generating them all was most of a step once the band gathers near the goal). Each robot's list
// is sorted by key; CandidateStream merges them in the same total order as sorting the union.
template <int D>
void Planner<D>::vertex_degenerate(std::span<const Vec<D>> pos, const PointKeyFn<D>& key, double half) {
  const auto n = pos.size();
  if (deg_of_ != h_ || deg_cache_.size() != n) {
    deg_cache_.assign(n, {});
    deg_blocked_.assign(n, {});
    deg_pos_.assign(n, Vec<D>::Constant(std::numeric_limits<double>::quiet_NaN()));
    deg_of_ = h_;
  }
  const PlannerDef& d = pdef_;
#pragma omp parallel for schedule(dynamic, 64) if (n > kParallelEdges)
  for (std::int64_t i = 0; i < static_cast<std::int64_t>(n); ++i) {
    const auto v = static_cast<std::size_t>(i);
    if (deg_pos_[v] == pos[v]) continue;  // NaN never equals: computed once
    auto& c = deg_cache_[v];
    c.clear();
    const Vec<D> g = h_->descent(pos[v]);
    const int id = static_cast<int>(i);
    vertex_degenerate_candidates<D>(id, pos[v], g, d.R, d.delta, key, 0, c);
    if (d.degenerate_both_ways) vertex_degenerate_candidates<D>(id, pos[v], Vec<D>(-g), d.R, d.delta, key, 100, c);
    if (d.degenerate_short_ring) {
      vertex_degenerate_candidates<D>(id, pos[v], g, d.R, half, key, 200, c);
      if (d.degenerate_both_ways) vertex_degenerate_candidates<D>(id, pos[v], Vec<D>(-g), d.R, half, key, 300, c);
    }
    std::sort(c.begin(), c.end(), [](const auto& a, const auto& b) { return a.key < b.key; });
    deg_blocked_[v].assign(c.size(), Blocked{});
    deg_pos_[v] = pos[v];
  }
}

template <int D>
Reject Planner<D>::feasible(std::span<const Vec<D>> pos, const Candidate& c,
                            std::vector<int>& viewers, Blocked* by) const {
  const double r = rdef_.radius;
  if (!env_.body_fits(c.p)) return Reject::Obstacle;
  if (const int k = bodies_.closer_than(c.p, 2 * r); k >= 0) {
    if (by) by->a = k;
    return Reject::BodyOverlap;
  }
  // Theorem 1 needs the tree's edges to survive: no sensing segment may touch the new body.
  // A segment of length <= R within r of p has an endpoint within R/2 + r of p: scan the sensing
  // edges of the robots in that box (each edge may be seen from both ends; the answer is an "any").
  bool cuts = false;
  const Vec<D> m = Vec<D>::Constant(0.5 * pdef_.R + r);
  bodies_.for_each_in_box(c.p - m, c.p + m, [&](int v) {
    for (const int w : sensing_.neighbors(v)) {
      if (cuts) return;
      if (surely_far_from_segment<D>(c.p, pos[v], pos[w], r)) continue;
      if (compare_point_segment_distance<D>(c.p, pos[v], pos[w], r) != Sign::Positive) {
        cuts = true;
        if (by) {
          by->a = v;
          by->b = w;
        }
      }
    }
  });
  if (cuts) return Reject::CutsSensingEdge;
  viewers.clear();
  for (const int v : c.key.simplex) {
    if (v < 0) continue;
    if (!env_.swept_clear(pos[v], c.p)) continue;
    if (bodies_.segment_near_body(pos[v], c.p, r, false, v, -1)) continue;
    viewers.push_back(v);
  }
  return viewers.empty() ? Reject::NotVisible : Reject::None;
}

// feasible() for a kept vertex candidate, reusing an earlier verdict while what decided it stands:
// an obstacle always; a body while it has not moved; a sensing edge while neither end moved and
// it is still an edge, once no body has come within 2r (that test comes first in feasible()).
// The same Reject as feasible() every time.
template <int D>
Reject Planner<D>::feasible_vertex(std::span<const Vec<D>> pos, const Candidate& c, int list,
                                   int index, std::vector<int>& viewers) {
  Blocked& m = deg_blocked_[static_cast<std::size_t>(list)][static_cast<std::size_t>(index)];
  if (known_blocked(list, index)) return m.reason;
  if (m.reason == Reject::CutsSensingEdge && unmoved_since(m.a, m.made) && unmoved_since(m.b, m.made) &&
      !bodies_.any_closer_than(c.p, 2 * rdef_.radius)) {
    const auto nb = sensing_.neighbors(m.a);
    if (std::binary_search(nb.begin(), nb.end(), m.b)) return m.reason;
  }
  Blocked by;
  by.reason = feasible(pos, c, viewers, &by);
  by.made = plan_no_;
  m = by.reason == Reject::Obstacle || by.reason == Reject::BodyOverlap ||
              by.reason == Reject::CutsSensingEdge
          ? by
          : Blocked{};
  return by.reason;
}

template <int D>
bool Planner<D>::push_clear(std::span<const Vec<D>> pos, const std::vector<int>& path,
                            const Vec<D>& f, std::vector<Move<D>>& moves) {
  const double r2 = 2 * rdef_.radius;
  moves.clear();
  bool ok = true;
  for (std::size_t k = path.size(); k-- > 0 && ok;) {
    Move<D> mv;
    mv.robot = path[k];
    mv.from = pos[mv.robot];
    mv.to = k + 1 == path.size() ? f : pos[path[k + 1]];
    if (!env_.swept_clear(mv.from, mv.to)) ok = false;
    // Bodies still at their start positions, then the ones that already arrived.
    if (ok && bodies_.segment_near_body(mv.from, mv.to, r2, true, mv.robot, -1, moved_)) ok = false;
    for (const Move<D>& done : moves) {
      if (!ok) break;
      if (compare_point_segment_distance<D>(done.to, mv.from, mv.to, r2) == Sign::Negative) ok = false;
    }
    moves.push_back(mv);
    moved_[static_cast<std::size_t>(mv.robot)] = 1;
  }
  for (const Move<D>& mv : moves) moved_[static_cast<std::size_t>(mv.robot)] = 0;
  if (!ok) moves.clear();
  return ok;
}

template <int D>
Reject Planner<D>::find_tail(std::span<const Vec<D>> pos, const Candidate& c,
                             const std::vector<int>& viewers, StepPlan<D>& plan) {
  // A bridge needs a tree of the motion-clear graph: a leaf of a spanning tree is no cut vertex
  // of it, so removing the tail cannot split what the node joins.
  if (bridging_) return tail_in(motion_, pos, c, viewers, plan);
  const Reject first = tail_in(push_, pos, c, viewers, plan);
  if (first == Reject::None || push_edges_.size() == motion_edges_.size()) return first;
  const Reject second = tail_in(motion_, pos, c, viewers, plan);
  if (second == Reject::None) return second;
  return first == Reject::PushBlocked || second == Reject::PushBlocked ? Reject::PushBlocked : second;
}

template <int D>
Reject Planner<D>::tail_in(const CsrGraph& g, std::span<const Vec<D>> pos, const Candidate& c,
                           const std::vector<int>& viewers, StepPlan<D>& plan) {
  const int n = static_cast<int>(pos.size());
  leaves_.clear();
  if (pdef_.tail == TailRule::Naive || bridging_) bfs_hop_tree(g, viewers, hk_, tree_);
  if (pdef_.tail == TailRule::Naive) {
    // Thesis Fig. 4.4 counterexample: farthest robot from the goal, no cut-vertex test.
    for (int i = 0; i < n; ++i)
      if (tree_.depth[static_cast<std::size_t>(i)] > 0) leaves_.push_back(i);
    std::sort(leaves_.begin(), leaves_.end(), [&](int a, int b) {
      if (hk_[a] != hk_[b]) return hk_[a] > hk_[b];
      return a < b;
    });
    if (leaves_.size() > 1) leaves_.erase(leaves_.begin() + 1, leaves_.end());
  } else if (bridging_) {
    // No progress is possible; the push's cost h(node) - h(tail) is smallest for the leaf
    // farthest from the goal.
    for (int i = 0; i < n; ++i)
      if (tree_.is_leaf[static_cast<std::size_t>(i)]) leaves_.push_back(i);
    std::sort(leaves_.begin(), leaves_.end(), [&](int a, int b) {
      if (hk_[a] != hk_[b]) return hk_[a] > hk_[b];
      const int da = tree_.depth[static_cast<std::size_t>(a)], db = tree_.depth[static_cast<std::size_t>(b)];
      if (da != db) return da > db;
      return a < b;
    });
  } else {
    // Only a non-cut robot farther from the goal than the node by eta can be the tail (the loop
    // below skips the others), so the tree is grown only as far as those robots need. Robots of
    // other components are never reached: wanting them would grow the whole tree.
    if (&g == &push_ && !push_label_ok_) {
      connected_components(push_, push_label_);
      push_label_ok_ = true;
    }
    const std::vector<int>& label = &g == &push_ ? push_label_ : motion_label_;
    const auto seen = [&](int i) {
      for (const int v : viewers)
        if (label[static_cast<std::size_t>(v)] == label[static_cast<std::size_t>(i)]) return true;
      return false;
    };
    wanted_.resize(static_cast<std::size_t>(n));
    int num = 0;
    for (int i = 0; i < n; ++i) {
      const auto k = static_cast<std::size_t>(i);
      const bool tail = !is_cut_[k] && hk_[k] > c.key.key + pdef_.eta && seen(i);
      wanted_[k] = tail ? 1 : 0;
      num += tail;
    }
    if (num == 0) return Reject::NoProgress;
    bfs_hop_tree_until(g, viewers, hk_, wanted_, num, tree_);
    for (const int i : tree_.order)
      if (wanted_[static_cast<std::size_t>(i)] && tree_.is_leaf[static_cast<std::size_t>(i)]) leaves_.push_back(i);
    std::sort(leaves_.begin(), leaves_.end(), [&](int a, int b) {
      const int da = tree_.depth[static_cast<std::size_t>(a)], db = tree_.depth[static_cast<std::size_t>(b)];
      if (da != db) return da > db;
      if (hk_[a] != hk_[b]) return hk_[a] > hk_[b];
      return a < b;
    });
  }
  const double hf = c.key.key;
  bool any_progress = false;
  int tried = 0;
  std::vector<int> path;
  for (const int leaf : leaves_) {
    if (!bridging_ && !(hk_[static_cast<std::size_t>(leaf)] > hf + pdef_.eta)) continue;
    if (pdef_.tail == TailRule::Deepest && is_cut_[static_cast<std::size_t>(leaf)]) continue;
    any_progress = true;
    if (++tried > pdef_.max_leaves) break;
    path.clear();
    for (int u = leaf; u >= 0; u = tree_.parent[static_cast<std::size_t>(u)]) path.push_back(u);
    // A one-robot path empties the head's position: the node must keep a link to the team.
    if (path.size() == 1 && !anchored(pos, c.p, leaf, viewers)) continue;
    if (!push_clear(pos, path, c.p, plan.moves)) continue;
    plan.status = PlanStatus::Moved;
    plan.kind = c.kind;
    plan.key = c.key;
    plan.frontier = c.p;
    plan.simplex.clear();
    for (const int v : c.key.simplex)
      if (v >= 0) plan.simplex.push_back(v);
    plan.viewers = viewers;
    plan.tail = leaf;
    plan.bridge = bridging_;
    plan.path = path;
    return Reject::None;
  }
  return any_progress ? Reject::PushBlocked : Reject::NoProgress;
}

template <int D>
bool Planner<D>::spans_components(const std::vector<int>& viewers) const {
  for (const int v : viewers)
    if (motion_label_[static_cast<std::size_t>(v)] != motion_label_[static_cast<std::size_t>(viewers.front())])
      return true;
  return false;
}

template <int D>
bool Planner<D>::may_progress(const Candidate& c, const std::vector<int>& viewers) const {
  for (const int v : viewers)
    if (comp_best_[static_cast<std::size_t>(motion_label_[static_cast<std::size_t>(v)])] >
        c.key.key + pdef_.eta)
      return true;
  return false;
}

// After `leaving` (the head, alone on its path) moves to p, p still needs a communication and
// sensing link to the team: another viewer (feasible() checked its sight line), or a robot
// within R - r whose sight line to p meets no obstacle and no body other than its two ends.
// R - r, not R: every body within r of that sight line is then within R of the anchor, so the
// anchor decides it alone from the robots it hears (the decentralized runtime does exactly that).
// Without this a robot whose only motion-clear tree is itself (its sensing links graze obstacles) could
// walk out of range: a stress mission did exactly that (thesis-sparse, map seed 7, 200 robots).
template <int D>
bool Planner<D>::anchored(std::span<const Vec<D>> pos, const Vec<D>& p, int leaving,
                          const std::vector<int>& viewers) const {
  for (const int v : viewers)
    if (v != leaving) return true;
  bool found = false;
  const double reach = pdef_.R - rdef_.radius;
  const Vec<D> m = Vec<D>::Constant(pdef_.R);
  bodies_.for_each_in_box(p - m, p + m, [&](int w) {
    if (found || w == leaving || !within<D>(p, pos[w], reach)) return;
    if (!env_.sight_clear(p, pos[w])) return;
    if (bodies_.segment_near_body(p, pos[w], rdef_.radius, false, w, leaving)) return;
    found = true;
  });
  return found;
}

template <int D>
bool Planner<D>::try_kind(std::span<const Vec<D>> pos, CandidateStream cands, bool record,
                          StepPlan<D>& plan) {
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
      why = cands.merged() ? feasible_vertex(pos, c, cands.last_list(), cands.last_index(), viewers)
                           : feasible(pos, c, viewers);
      // The bridge pass looks only at candidates whose viewers lie in several motion components.
      if (bridging_ && (why != Reject::None || !spans_components(viewers))) {
        --plan.candidates_examined;
        continue;
      }
      if (why == Reject::None && !bridging_ && !may_progress(c, viewers)) why = Reject::NoProgress;
      if (why == Reject::None) {
        ++searched;
        why = find_tail(pos, c, viewers, plan);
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
  skip_known_ = !record;  // a recorded plan lists every candidate with its reason
  lap_plan_ = &plan;
  lap_t_ = std::chrono::steady_clock::now();
  sense(pos);
  plan.comm_components = count_components(static_cast<int>(pos.size()), cx_.edges(), labels_);
  plan.sensing_components = connected_components(sensing_, labels_);
  plan.motion_components = static_cast<int>(comp_best_.size());
  if (record) {
    plan.component_best = comp_best_;
    plan.component_size.assign(comp_best_.size(), 0);
    for (const int l : motion_label_) ++plan.component_size[static_cast<std::size_t>(l)];
  }
  lap(PlanPhase::Graphs);
  std::vector<Candidate> cands;
  fence_candidates(pos, cands, plan.num_fences);
  lap(PlanPhase::Fences);
  const auto done = [&] {
    lap(PlanPhase::Search);
    lap_plan_ = nullptr;
  };
  const bool may_bridge =
      pdef_.bridge_components && pdef_.tail == TailRule::Deepest && comp_best_.size() > 1;
  std::vector<Candidate> fence_cands;
  if (may_bridge) fence_cands = cands;
  if (try_kind(pos, CandidateStream(cands), record, plan)) return done(), plan;
  for (int k = D - 2; k >= 0; --k)
    if (try_kind(pos, degenerate_candidates(pos, k, cands), record, plan)) return done(), plan;
  // Bridge (README, "Bridge"): no candidate makes progress, but the motion-clear graph has several
  // components, so some robots can never be reached by a push. A candidate whose viewers lie in
  // two or more of them joins them: its node keeps swept-clear, body-free lines to those viewers.
  // The tail is a leaf of a motion-clear tree (not a cut vertex of the sensing graph, as always)
  // and needs no progress; afterwards those components are one and pushes can reach their robots.
  if (may_bridge) {
    bridging_ = true;
    bool found = try_kind(pos, CandidateStream(fence_cands), record, plan);
    for (int k = D - 2; k >= 0 && !found; --k)
      found = try_kind(pos, degenerate_candidates(pos, k, cands), record, plan);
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
