#include "coordination/planner/candidates.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "coordination/planner/feasibility.hpp"
#include "geometry/assert.hpp"
#include "geometry/virtual_node.hpp"

namespace ripsnav::planner_detail {

namespace {
constexpr double kNoKey = std::numeric_limits<double>::quiet_NaN();
}  // namespace

template <int D>
void OrderedOnDemand<D>::order_next_block() {
  RIPSNAV_ASSERT(sorted < items.size(), "read past the end of a candidate list");
  const auto less = [](const Candidate<D>& a, const Candidate<D>& b) { return a.key < b.key; };
  const std::size_t end = std::min(items.size(), sorted + std::max<std::size_t>(64, sorted));
  const auto first = items.begin() + static_cast<std::ptrdiff_t>(sorted);
  const auto mid = items.begin() + static_cast<std::ptrdiff_t>(end);
  if (end < items.size()) std::nth_element(first, mid, items.end(), less);
  std::sort(first, mid, less);
  sorted = end;
}

template <int D>
void Candidates<D>::fence_candidates(const StepView<D>& s, const EdgeFacts<D>& facts,
                                     OrderedOnDemand<D>& list, int& nf) {
  list.reset();
  std::vector<Candidate<D>>& out = list.items;
  const double R = s.def.R, delta = s.def.delta;
  std::vector<Fence<D>> fences =
      facts.have_prev ? find_fences<D>(facts.cx, s.pos, R, delta, facts.moved_now,
                                       facts.changed_ridges, prev_fences)
                      : find_fences<D>(facts.cx, s.pos, R, delta);
  // Both lists are in the lexicographic order of their simplices: merge them for known keys.
  keys_scratch.assign(fences.size(), {kNoKey, kNoKey});
  std::size_t j = 0;
  const bool reuse = facts.have_prev && prev_keys.size() == prev_fences.size();
  for (std::size_t i = 0; i < fences.size(); ++i) {
    const Fence<D>& f = fences[i];
    if (reuse)
      while (j < prev_fences.size() && prev_fences[j].simplex < f.simplex) ++j;
    const Fence<D>* old = reuse && j < prev_fences.size() && prev_fences[j].simplex == f.simplex
                              ? &prev_fences[j]
                              : nullptr;
    for (const Side side : {Side::Positive, Side::Negative}) {
      const bool pos_side = side == Side::Positive;
      const bool outer = pos_side ? f.outer_positive : f.outer_negative;
      const VirtualNode<D>& vn = pos_side ? f.node_positive : f.node_negative;
      if (!outer || !vn.ok()) continue;
      double key = kNoKey;
      if (old != nullptr) {
        const VirtualNode<D>& ovn = pos_side ? old->node_positive : old->node_negative;
        const double ok = prev_keys[j][pos_side ? 0 : 1];
        if (!std::isnan(ok) && ovn.ok() && ovn.p == vn.p) key = ok;
      }
      if (std::isnan(key)) key = s.h.value(vn.p);
      keys_scratch[i][pos_side ? 0 : 1] = key;
      Candidate<D> c;
      c.kind = FrontierKind::Fence;
      c.p = vn.p;
      c.key.key = key;
      c.key.kind = 0;
      for (int d = 0; d < D; ++d) c.key.simplex[static_cast<std::size_t>(d)] = f.simplex[static_cast<std::size_t>(d)];
      c.key.side = static_cast<std::int8_t>(to_int(side));
      out.push_back(c);
    }
  }
  prev_fences.swap(fences);
  prev_keys.swap(keys_scratch);
  nf = static_cast<int>(prev_fences.size());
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
CandidateStream<D>::CandidateStream(
    const std::vector<std::vector<DegenerateFrontierCandidate<D>>>& lists, FrontierKind kind,
    Feasibility<D>* skip_known, std::span<const std::uint8_t> skip_lists)
    : lists_(&lists), kind_(kind), skip_(skip_known) {
  for (std::size_t l = 0; l < lists.size(); ++l) {
    if (!skip_lists.empty() && skip_lists[l]) continue;
    const int i = first_open(static_cast<int>(l), 0);
    if (static_cast<std::size_t>(i) < lists[l].size())
      heap_.push_back({lists[l][static_cast<std::size_t>(i)].key, static_cast<int>(l), i});
  }
  std::make_heap(heap_.begin(), heap_.end(), later<Head>);
}

template <int D>
int CandidateStream<D>::first_open(int list, int from) {
  const auto size = static_cast<int>((*lists_)[static_cast<std::size_t>(list)].size());
  while (skip_ != nullptr && from < size && skip_->known_rejected(list, from)) {
    ++from;
    ++skipped_;
  }
  return from;
}

template <int D>
std::int64_t CandidateStream<D>::remaining() const {
  if (list_ != nullptr) return static_cast<std::int64_t>(list_->size() - at_);
  if (ordered_ != nullptr) return static_cast<std::int64_t>(ordered_->items.size() - at_);
  if (flat_ != nullptr) return static_cast<std::int64_t>(flat_->size() - at_);
  std::int64_t n = 0;
  for (const Head& h : heap_)
    n += static_cast<std::int64_t>((*lists_)[static_cast<std::size_t>(h.list)].size()) - h.index;
  return n;
}

// Keys are a total order (CandidateKey ends in simplex and sample ids), so the merge yields
// exactly the order of sorting everything.
template <int D>
bool CandidateStream<D>::next(Candidate<D>& c) {
  if (list_ != nullptr) {
    if (at_ == list_->size()) return false;
    c = (*list_)[at_++];
    return true;
  }
  if (ordered_ != nullptr) {
    if (at_ == ordered_->items.size()) return false;
    c = ordered_->at(at_++);
    return true;
  }
  if (flat_ != nullptr) {
    while (skip_ != nullptr && at_ < flat_->size() && skip_->edge_known_rejected(at_)) {
      ++at_;
      ++skipped_;
    }
    if (at_ == flat_->size()) return false;
    const auto& dc = (*flat_)[at_];
    c = {dc.key, kind_, dc.p};
    last_index_ = static_cast<int>(at_++);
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
CandidateStream<D> Candidates<D>::degenerate_candidates(const StepView<D>& s,
                                                        const EdgeFacts<D>& facts, int k,
                                                        Feasibility<D>& kept, bool skip_known,
                                                        std::span<const std::uint8_t> moved) {
  const std::span<const Vec<D>> pos = s.pos;
  const GoalHeuristic<D>* h = &s.h;
  const PointKeyFn<D> key = [h](const Vec<D>& p) { return h->value(p); };
  const DescentDirectionFn<D> dir = [h, pos, moved](std::span<const int> ids) {
    // A zero direction proposes nothing: no robot of the simplex can be a later push's viewer.
    if (!moved.empty() && std::all_of(ids.begin(), ids.end(), [&](int i) { return moved[static_cast<std::size_t>(i)] != 0; }))
      return Vec<D>(Vec<D>::Zero());
    Vec<D> c = Vec<D>::Zero();
    for (const int i : ids) c += pos[static_cast<std::size_t>(i)];
    return h->descent(c / static_cast<double>(ids.size()));
  };
  // Rings: R - delta (the thesis's distance) and, with degenerate_short_ring, half of it; each ring
  // ahead along g and (degenerate_both_ways) along -g. Sample ids: +100 behind, +200 short ring.
  const double half = 0.5 * (s.def.R + s.def.delta);  // distance (R - delta) / 2 from the simplex
  if (k == 0) {
    vertex_degenerate(s, key, half, kept, moved);
    return CandidateStream<D>(deg_cache, FrontierKind::Degenerate0, skip_known ? &kept : nullptr, moved);
  }
  edge_degenerate(s, facts, key, dir, half, kept, moved);
  return CandidateStream<D>(edge_found, FrontierKind::Degenerate1, skip_known ? &kept : nullptr);
}

// An edge's candidates depend only on its ends' positions, on whether both moved earlier in the
// step (then it proposes nothing), and on the heuristic; an edge with unchanged ends is still an
// edge (the complex is the R-graph of the positions). So the kept candidates of such edges plus
// the regenerated ones of the others, merged, are exactly the sorted union made from scratch.
template <int D>
void Candidates<D>::edge_degenerate(const StepView<D>& s, const EdgeFacts<D>& facts,
                                    const PointKeyFn<D>& key, const DescentDirectionFn<D>& dir,
                                    double half, Feasibility<D>& kept,
                                    std::span<const std::uint8_t> moved) {
  if constexpr (D == 3) {
    const std::span<const Vec<D>> pos = s.pos;
    const std::size_t n = pos.size();
    std::vector<Blocked>& verdicts = kept.edge_blocked;
    if (edge_of != &s.h || edge_pos.size() != n || verdicts.size() != edge_found.size()) {
      edge_found.clear();
      verdicts.clear();
      edge_pos.assign(n, Vec<D>::Constant(std::numeric_limits<double>::quiet_NaN()));
      edge_moved.assign(n, 0);
      edge_of = &s.h;
    }
    edge_stale.resize(n);
    bool any_stale = false;
    for (std::size_t v = 0; v < n; ++v) {
      const std::uint8_t m = moved.empty() ? 0 : moved[v];
      edge_stale[v] = !(edge_pos[v] == pos[v]) || edge_moved[v] != m;  // NaN: never equal
      any_stale = any_stale || edge_stale[v];
      edge_pos[v] = pos[v];
      edge_moved[v] = m;
    }
    if (!any_stale) return;  // the bridge pass's second look, or a step where nothing moved
    const auto stale = [&](const auto& e) {
      return edge_stale[static_cast<std::size_t>(e[0])] || edge_stale[static_cast<std::size_t>(e[1])];
    };
    edge_todo.clear();
    const auto& edges = facts.cx.edges();
    for (std::size_t i = 0; i < edges.size(); ++i)
      if (stale(edges[i])) edge_todo.push_back(static_cast<int>(i));
    edge_fresh.clear();
    const DescentDirectionFn<D> back = [&dir](std::span<const int> ids) { return Vec<D>(-dir(ids)); };
    const auto add = [&](double delta, const DescentDirectionFn<D>& d, int offset) {
      edge_degenerate_candidates(facts.cx, pos, edge_todo, s.def.R, delta, key, d, offset, edge_fresh);
    };
    add(s.def.delta, dir, 0);
    if (s.def.degenerate_both_ways) add(s.def.delta, back, 100);
    if (s.def.degenerate_short_ring) {
      add(half, dir, 200);
      if (s.def.degenerate_both_ways) add(half, back, 300);
    }
    std::sort(edge_fresh.begin(), edge_fresh.end(),
              [](const auto& a, const auto& b) { return a.key < b.key; });
    // The kept entries of unchanged edges (with their verdicts) and the fresh ones (no verdict),
    // merged; keys are distinct (a total order), so the merge is the sorted union.
    edge_merged.clear();
    std::vector<Blocked>& merged_verdicts = kept.edge_scratch;
    merged_verdicts.clear();
    std::size_t f = 0;
    for (std::size_t i = 0; i < edge_found.size(); ++i) {
      const auto& c = edge_found[i];
      if (stale(c.key.simplex)) continue;
      for (; f < edge_fresh.size() && edge_fresh[f].key < c.key; ++f) {
        edge_merged.push_back(edge_fresh[f]);
        merged_verdicts.push_back(Blocked{});
      }
      edge_merged.push_back(c);
      merged_verdicts.push_back(verdicts[i]);
    }
    for (; f < edge_fresh.size(); ++f) {
      edge_merged.push_back(edge_fresh[f]);
      merged_verdicts.push_back(Blocked{});
    }
    edge_found.swap(edge_merged);
    verdicts.swap(merged_verdicts);
  }
}

// Vertex candidates depend only on the vertex's position and the heuristic (its value and its
// descent there): those of robots that did not move are kept from earlier steps (at 10k robots,
// generating them all was most of a step once the band gathers near the goal). Each robot's list
// is sorted by key; CandidateStream merges them in the same total order as sorting the union.
// A robot's list depends on its position only (the simplex id orders nothing within one list),
// and a push moves each path robot exactly onto its parent's place: such a robot takes the list
// its parent made there (ids renamed) instead of evaluating the heuristic 44 times again, with
// the parent's kept verdicts (they follow places).
template <int D>
void Candidates<D>::vertex_degenerate(const StepView<D>& s, const PointKeyFn<D>& key, double half,
                                      Feasibility<D>& kept, std::span<const std::uint8_t> moved) {
  const std::span<const Vec<D>> pos = s.pos;
  const auto n = pos.size();
  if (deg_of != &s.h || deg_cache.size() != n) {
    deg_cache.assign(n, {});
    kept.forget_all(n);
    deg_pos.assign(n, Vec<D>::Constant(std::numeric_limits<double>::quiet_NaN()));
    deg_of = &s.h;
  }
  deg_todo.clear();
  for (std::size_t v = 0; v < n; ++v)  // NaN never equals: computed once
    if (!(deg_pos[v] == pos[v]) && (moved.empty() || !moved[v])) deg_todo.push_back(static_cast<int>(v));
  // The old lists of the robots to redo, by the place they were made for (places are distinct).
  const auto by_place = [&](int a, int b) {
    return coords_less<D>(deg_pos[static_cast<std::size_t>(a)], deg_pos[static_cast<std::size_t>(b)]);
  };
  deg_donors.assign(deg_todo.begin(), deg_todo.end());
  std::sort(deg_donors.begin(), deg_donors.end(), by_place);
  deg_old.resize(deg_donors.size());
  deg_old_blocked.resize(deg_donors.size());
  for (std::size_t k = 0; k < deg_donors.size(); ++k) {
    const auto v = static_cast<std::size_t>(deg_donors[k]);
    deg_old[k].swap(deg_cache[v]);
    deg_old_blocked[k].swap(kept.deg_blocked[v]);
  }
  const PlannerDef& d = s.def;
  const GoalHeuristic<D>& h = s.h;
#pragma omp parallel for schedule(dynamic, 64) if (deg_todo.size() > kParallelEdges / 64)
  for (std::int64_t t = 0; t < static_cast<std::int64_t>(deg_todo.size()); ++t) {
    const int id = deg_todo[static_cast<std::size_t>(t)];
    const auto v = static_cast<std::size_t>(id);
    auto& c = deg_cache[v];
    c.clear();
    const auto it = std::lower_bound(deg_donors.begin(), deg_donors.end(), pos[v], [&](int a, const Vec<D>& q) {
      return coords_less<D>(deg_pos[static_cast<std::size_t>(a)], q);
    });
    if (it != deg_donors.end() && deg_pos[static_cast<std::size_t>(*it)] == pos[v]) {
      // Verdicts name robots but are about places (Feasibility::occupied_since): they come too.
      const auto k = static_cast<std::size_t>(it - deg_donors.begin());
      c = deg_old[k];
      for (auto& e : c) e.key.simplex[0] = id;
      kept.deg_blocked[v] = deg_old_blocked[k];
      continue;
    }
    const Vec<D> g = h.descent(pos[v]);
    vertex_degenerate_candidates<D>(id, pos[v], g, d.R, d.delta, key, 0, c);
    if (d.degenerate_both_ways) vertex_degenerate_candidates<D>(id, pos[v], Vec<D>(-g), d.R, d.delta, key, 100, c);
    if (d.degenerate_short_ring) {
      vertex_degenerate_candidates<D>(id, pos[v], g, d.R, half, key, 200, c);
      if (d.degenerate_both_ways) vertex_degenerate_candidates<D>(id, pos[v], Vec<D>(-g), d.R, half, key, 300, c);
    }
    std::sort(c.begin(), c.end(), [](const auto& a, const auto& b) { return a.key < b.key; });
    kept.forget(v, c.size());
  }
  for (const int id : deg_todo) deg_pos[static_cast<std::size_t>(id)] = pos[static_cast<std::size_t>(id)];
}

template <int D>
void Candidates<D>::passage_candidates(const StepView<D>& s, std::vector<Candidate<D>>& out) const {
  out.clear();
  const double L = s.def.R - s.def.delta;
  for (std::size_t v = 0; v < s.pos.size(); ++v) {
    const std::vector<Vec<D>> pts = s.h.descent_path(s.pos[v], L, 0.5 * s.robot.radius);
    for (std::size_t k = 0; k < pts.size(); ++k) {
      Candidate<D> c;
      c.kind = FrontierKind::Passage;
      c.p = pts[k];
      c.key.key = s.h.value(pts[k]);
      c.key.kind = static_cast<std::int8_t>(D);
      c.key.simplex = {static_cast<int>(v), -1, -1};
      c.key.side = 0;
      c.key.sample = static_cast<int>(k);
      out.push_back(c);
    }
  }
  std::sort(out.begin(), out.end(), [](const Candidate<D>& a, const Candidate<D>& b) { return a.key < b.key; });
}

template class CandidateStream<2>;
template class CandidateStream<3>;
template struct OrderedOnDemand<2>;
template struct OrderedOnDemand<3>;
template struct Candidates<2>;
template struct Candidates<3>;

}  // namespace ripsnav::planner_detail
