#include "coordination/planner/tails.hpp"

#include <algorithm>
#include <array>
#include <limits>

#include "geometry/assert.hpp"
#include "geometry/predicates.hpp"

namespace ripsnav::planner_detail {

namespace {
// A counting sort of the robots by label: start[l] .. start[l + 1] in out are label l's, ascending.
void group_by_label(const std::vector<int>& label, int labels, std::vector<int>& start,
                    std::vector<int>& out, std::vector<int>& at) {
  start.assign(static_cast<std::size_t>(labels) + 1, 0);
  for (const int l : label) ++start[static_cast<std::size_t>(l) + 1];
  for (std::size_t l = 0; l < static_cast<std::size_t>(labels); ++l) start[l + 1] += start[l];
  out.resize(label.size());
  at.assign(start.begin(), start.end() - 1);  // the next free slot per label
  for (std::size_t k = 0; k < label.size(); ++k)
    out[static_cast<std::size_t>(at[static_cast<std::size_t>(label[k])]++)] = static_cast<int>(k);
}
}  // namespace

template <int D>
void Tails<D>::prepare(const StepView<D>& s, const EdgeFacts<D>& facts, int components) {
  const std::span<const Vec<D>> pos = s.pos;
  const int n = static_cast<int>(pos.size());
  // Heuristic values change only for robots that moved (or when the heuristic changed).
  const bool keep_h = facts.have_prev && hk.size() == static_cast<std::size_t>(n) && hk_of == &s.h;
  hk.resize(static_cast<std::size_t>(n));
  hk_of = &s.h;
#pragma omp parallel for schedule(static) if (static_cast<std::size_t>(n) > kParallelEdges)
  for (int i = 0; i < n; ++i) {
    const auto k = static_cast<std::size_t>(i);
    if (!keep_h || facts.moved_now[k]) hk[k] = s.h.value(pos[i]);
  }
  // Per motion-graph component, the largest heuristic value a tail could have (any robot for the
  // naive rule, non-cut robots otherwise): a candidate whose viewers' components cannot beat it
  // makes no progress, decided without a tree and without counting against the candidate cap.
  maybe_tail.resize(static_cast<std::size_t>(n));
  for (std::size_t k = 0; k < static_cast<std::size_t>(n); ++k)
    maybe_tail[k] = later == nullptr ? !facts.is_cut[k]
                                     : !(later->moved[k] || later->linked[k] || later->near_tail[k]);
  // tail_hk: the heuristic value of each robot that may be the tail (the whole rule, a later
  // push's link test included: memoized per step), else -inf, so that a candidate's possible
  // tails are one comparison each.
  constexpr double kNone = -std::numeric_limits<double>::infinity();
  tail_hk.resize(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    const auto k = static_cast<std::size_t>(i);
    tail_hk[k] = maybe_tail[k] && (later == nullptr || link_ok(i)) ? hk[k] : kNone;
  }
  comp_best.assign(static_cast<std::size_t>(components), kNone);
  for (std::size_t k = 0; k < static_cast<std::size_t>(n); ++k) {
    const double v = s.def.tail == TailRule::Deepest ? tail_hk[k] : hk[k];
    double& b = comp_best[static_cast<std::size_t>(facts.motion_label[k])];
    if (v > b) b = v;
  }
  best_any = kNone;
  for (const double b : comp_best) best_any = std::max(best_any, b);
  group_motion(facts, components);
  push_label_ok = false;
}


template <int D>
void Tails<D>::group_motion(const EdgeFacts<D>& facts, int components) {
  group_by_label(facts.motion_label, components, member_start[0], members[0], member_fill);
}

template <int D>
void Tails<D>::push_labels(const EdgeFacts<D>& facts) {
  if (push_label_ok) return;
  const int count = connected_components(facts.push, push_label);
  group_by_label(push_label, count, member_start[1], members[1], member_fill);
  push_label_ok = true;
}

template <int D>
Reject Tails<D>::find_tail(const StepView<D>& s, const EdgeFacts<D>& facts,
                           const PointGrid<D>& bodies, TreeSearch<D>& ts, const Candidate<D>& c,
                           const std::vector<int>& viewers, bool bridging, StepPlan<D>& plan) const {
  PushCheck<D>& push = ts.push;
  const auto in = [&](const CsrGraph& g) {
    return tail_in(g, s, facts, bodies, ts, c, viewers, bridging, plan);
  };
  // Every path of a tree rooted at the viewers begins with a viewer's move to the node. When all
  // of those are blocked, so is every push: the candidate is rejected as the trees would reject
  // it (PushBlocked or NoProgress; only the recorded reason would differ, so a recorded plan
  // still grows them). In a packed crowd this spares a tree of the whole team per candidate.
  if (!want_reason) {
    bool any_head = false;
    for (const int v : viewers) any_head = any_head || push.head_clear(s, bodies, v, c.p);
    if (!any_head) {
      ++plan.trees_skipped;
      return Reject::PushBlocked;
    }
  }
  // A bridge needs a tree of the motion-clear graph: a leaf of a spanning tree is no cut vertex
  // of it, so removing the tail cannot split what the node joins.
  if (bridging) return in(facts.motion);
  const Reject first = in(facts.push);
  if (first == Reject::None || facts.push.adj.size() == facts.motion.adj.size()) return first;
  const Reject second = in(facts.motion);
  if (second == Reject::None) return second;
  return first == Reject::PushBlocked || second == Reject::PushBlocked ? Reject::PushBlocked : second;
}

// The possible tails a tree from `viewers` in g may end at, flagged in `wanted`; returns how many.
// Only a non-cut robot farther from the goal than the node by eta can be the tail (tail_in skips
// the others), so the tree is grown only as far as those robots need. Robots of other components
// are never reached: wanting them would grow the whole tree.
template <int D>
int Tails<D>::want_tails(const CsrGraph& g, const EdgeFacts<D>& facts, const Candidate<D>& c,
                         const std::vector<int>& viewers, double eta,
                         std::vector<std::uint8_t>& wanted) const {
  RIPSNAV_ASSERT(&g != &facts.push || push_label_ok, "push_labels() ran for this step");
  const std::vector<int>& label = &g == &facts.push ? push_label : facts.motion_label;
  // The viewers' components (at most a few distinct labels).
  std::array<int, 4> vl{};
  std::size_t nvl = 0;
  bool many = false;
  for (const int v : viewers) {
    const int l = label[static_cast<std::size_t>(v)];
    if (std::find(vl.begin(), vl.begin() + static_cast<std::ptrdiff_t>(nvl), l) !=
        vl.begin() + static_cast<std::ptrdiff_t>(nvl))
      continue;
    if (nvl == vl.size()) many = true;
    else vl[nvl++] = l;
  }
  const auto seen = [&](int i) {  // many: i's component is some viewer's
    const int l = label[static_cast<std::size_t>(i)];
    for (const int v : viewers)
      if (label[static_cast<std::size_t>(v)] == l) return true;
    return false;
  };
  const int n = static_cast<int>(tail_hk.size());
  wanted.resize(static_cast<std::size_t>(n));
  int num = 0;
  const double beat = c.key.key + eta;
  if (!many) {
    // The robots of the viewers' components only (a few hundred of 10,000 in a later push).
    const std::size_t which = &g == &facts.push ? 1 : 0;
    const std::vector<int>& start = member_start[which];
    const std::vector<int>& robots = members[which];
    for (std::size_t q = 0; q < nvl; ++q) {
      const auto l = static_cast<std::size_t>(vl[q]);
      for (int j = start[l]; j < start[l + 1]; ++j) {
        const auto k = static_cast<std::size_t>(robots[static_cast<std::size_t>(j)]);
        const auto tail = static_cast<std::uint8_t>(tail_hk[k] > beat);
        wanted[k] = tail;
        num += tail;
      }
    }
  } else {
    for (int i = 0; i < n; ++i) {
      const auto k = static_cast<std::size_t>(i);
      const bool tail = tail_hk[k] > beat && seen(i);
      wanted[k] = tail ? 1 : 0;
      num += tail;
    }
  }
  return num;
}

template <int D>
Reject Tails<D>::tail_in(const CsrGraph& g, const StepView<D>& s, const EdgeFacts<D>& facts,
                         const PointGrid<D>& bodies, TreeSearch<D>& ts, const Candidate<D>& c,
                         const std::vector<int>& viewers, bool bridging, StepPlan<D>& plan) const {
  HopTree& tree = ts.tree;
  std::vector<int>& leaves = ts.leaves;
  std::vector<std::uint8_t>& wanted = ts.wanted;
  PushCheck<D>& push = ts.push;
  const std::span<const Vec<D>> pos = s.pos;
  const PlannerDef& pdef = s.def;
  const int n = static_cast<int>(pos.size());
  leaves.clear();
  if (pdef.tail == TailRule::Naive || bridging) bfs_hop_tree(g, viewers, hk, tree);
  if (pdef.tail == TailRule::Naive) {
    // Thesis Fig. 4.4 counterexample: farthest robot from the goal, no cut-vertex test.
    for (int i = 0; i < n; ++i)
      if (tree.depth[static_cast<std::size_t>(i)] > 0) leaves.push_back(i);
    std::sort(leaves.begin(), leaves.end(), [&](int a, int b) {
      if (hk[a] != hk[b]) return hk[a] > hk[b];
      return a < b;
    });
    if (leaves.size() > 1) leaves.erase(leaves.begin() + 1, leaves.end());
  } else if (bridging) {
    // No progress is possible; the push's cost h(node) - h(tail) is smallest for the leaf
    // farthest from the goal.
    for (int i = 0; i < n; ++i)
      if (tree.is_leaf[static_cast<std::size_t>(i)]) leaves.push_back(i);
    std::sort(leaves.begin(), leaves.end(), [&](int a, int b) {
      if (hk[a] != hk[b]) return hk[a] > hk[b];
      const int da = tree.depth[static_cast<std::size_t>(a)], db = tree.depth[static_cast<std::size_t>(b)];
      if (da != db) return da > db;
      return a < b;
    });
  } else {
    const int num = want_tails(g, facts, c, viewers, pdef.eta, wanted);
    if (num == 0) return Reject::NoProgress;
    bfs_hop_tree_until(g, viewers, hk, wanted, num, tree);
    for (const int i : tree.order)
      if (wanted[static_cast<std::size_t>(i)] && tree.is_leaf[static_cast<std::size_t>(i)]) leaves.push_back(i);
    std::sort(leaves.begin(), leaves.end(), [&](int a, int b) {
      const int da = tree.depth[static_cast<std::size_t>(a)], db = tree.depth[static_cast<std::size_t>(b)];
      if (da != db) return da > db;
      if (hk[a] != hk[b]) return hk[a] > hk[b];
      return a < b;
    });
  }
  const double hf = c.key.key;
  bool any_progress = false;
  int tried = 0;
  std::vector<int>& path = ts.path;
  push.begin_tree(static_cast<std::size_t>(n));
  constexpr double kNone = -std::numeric_limits<double>::infinity();
  for (const int leaf : leaves) {
    if (!bridging && !(hk[static_cast<std::size_t>(leaf)] > hf + pdef.eta)) continue;
    // possible_tail(leaf), read from tail_hk (prepare() ran every link test): no memo written.
    if (pdef.tail == TailRule::Deepest && tail_hk[static_cast<std::size_t>(leaf)] == kNone) continue;
    any_progress = true;
    if (++tried > pdef.max_leaves) break;
    path.clear();
    for (int u = leaf; u >= 0; u = tree.parent[static_cast<std::size_t>(u)]) path.push_back(u);
    // A one-robot path empties the head's position: the node must keep a link to the team.
    int a = kNoAnchorNeeded;
    if (path.size() == 1) {
      a = anchor_for(s, bodies, c.p, leaf, viewers,
                     later != nullptr ? std::span<const std::uint8_t>(later->moved) : std::span<const std::uint8_t>());
      if (a == kNoAnchor) continue;
    }
    if (!push.tree_path_clear(s, bodies, tree.parent, leaf, c.p)) continue;
    PushCheck<D>::path_moves(s, path, c.p, plan.moves);
    plan.status = PlanStatus::Moved;
    plan.kind = c.kind;
    plan.key = c.key;
    plan.frontier = c.p;
    plan.simplex.clear();
    for (const int v : c.key.simplex)
      if (v >= 0) plan.simplex.push_back(v);
    plan.viewers = viewers;
    plan.tail = leaf;
    plan.bridge = bridging;
    plan.path = path;
    ts.anchor = a;
    return Reject::None;
  }
  return any_progress ? Reject::PushBlocked : Reject::NoProgress;
}

template <int D>
bool Tails<D>::spans_components(const EdgeFacts<D>& facts, const std::vector<int>& viewers) {
  const std::vector<int>& label = facts.motion_label;
  for (const int v : viewers)
    if (label[static_cast<std::size_t>(v)] != label[static_cast<std::size_t>(viewers.front())])
      return true;
  return false;
}

template <int D>
bool Tails<D>::simplex_may_progress(const PlannerDef& def, const EdgeFacts<D>& facts,
                                    const Candidate<D>& c, std::span<const std::uint8_t> moved) const {
  for (const int v : c.key.simplex) {
    if (v < 0 || (!moved.empty() && moved[static_cast<std::size_t>(v)])) continue;
    if (comp_best[static_cast<std::size_t>(facts.motion_label[static_cast<std::size_t>(v)])] >
        c.key.key + def.eta)
      return true;
  }
  return false;
}

template <int D>
bool Tails<D>::may_progress(const PlannerDef& def, const EdgeFacts<D>& facts, const Candidate<D>& c,
                            const std::vector<int>& viewers) const {
  for (const int v : viewers)
    if (comp_best[static_cast<std::size_t>(facts.motion_label[static_cast<std::size_t>(v)])] >
        c.key.key + def.eta)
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
int Tails<D>::anchor_for(const StepView<D>& s, const PointGrid<D>& bodies, const Vec<D>& p,
                         int leaving, const std::vector<int>& viewers,
                         std::span<const std::uint8_t> moved) {
  const std::span<const Vec<D>> pos = s.pos;
  for (const int v : viewers)
    if (v != leaving) return kNoAnchorNeeded;
  int found = kNoAnchor;
  const double reach = s.def.R - s.robot.radius;
  const Vec<D> m = Vec<D>::Constant(s.def.R);
  bodies.for_each_in_box(p - m, p + m, [&](int w) {
    if (found != kNoAnchor || w == leaving || !within<D>(p, pos[w], reach)) return;
    if (!moved.empty() && moved[static_cast<std::size_t>(w)]) return;
    if (!s.env.sight_clear(p, pos[w])) return;
    if (bodies.segment_near_body(p, pos[w], s.robot.radius, false, w, leaving)) return;
    found = w;
  });
  return found;
}

// A robot's link is its g0 neighbours and the g0 edges among them, so it can change only when
// an edge at the robot changed or an edge between two of its neighbours did: for every changed
// edge v-w, v, w and their common neighbours before and after are forgotten.
template <int D>
void Tails<D>::begin_later(const CsrGraph& g0) {
  const int n = g0.num_vertices();
  if (memo_g0.num_vertices() != n || link_memo.size() != static_cast<std::size_t>(n)) {
    link_memo.assign(static_cast<std::size_t>(n), 0);
    memo_g0 = g0;
    return;
  }
  const auto forget_common = [&](const CsrGraph& g, int v, int w) {
    const auto a = g.neighbors(v), b = g.neighbors(w);
    std::size_t i = 0, j = 0;
    while (i < a.size() && j < b.size()) {
      if (a[i] < b[j]) ++i;
      else if (b[j] < a[i]) ++j;
      else link_memo[static_cast<std::size_t>(a[i])] = 0, ++i, ++j;
    }
  };
  const auto changed = [&](int v, int w) {
    link_memo[static_cast<std::size_t>(v)] = 0;
    link_memo[static_cast<std::size_t>(w)] = 0;
    forget_common(memo_g0, v, w);
    forget_common(g0, v, w);
  };
  for (int v = 0; v < n; ++v) {
    const auto was = memo_g0.neighbors(v), now = g0.neighbors(v);
    if (std::equal(was.begin(), was.end(), now.begin(), now.end())) continue;
    // The symmetric difference, each edge once (from its smaller end).
    std::size_t i = 0, j = 0;
    while (i < was.size() || j < now.size()) {
      int w;
      if (j == now.size() || (i < was.size() && was[i] < now[j])) w = was[i++];
      else if (i == was.size() || now[j] < was[i]) w = now[j++];
      else {
        ++i, ++j;
        continue;
      }
      if (v < w) changed(v, w);
    }
  }
  memo_g0 = g0;
}

template <int D>
bool Tails<D>::link_ok(int k) {
  std::uint8_t& m = link_memo[static_cast<std::size_t>(k)];
  if (m == 0) m = link_connected(later->g0, k, link_seen, link_queue) ? 1 : 2;
  return m == 1;
}

template struct Tails<2>;
template struct Tails<3>;

}  // namespace ripsnav::planner_detail
