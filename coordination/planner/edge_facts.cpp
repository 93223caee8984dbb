#include "coordination/planner/edge_facts.hpp"

#include <algorithm>

namespace ripsnav::planner_detail {

// Incremental edge facts. Facts belong to places: an edge's line of sight, swept clearance and 2r
// body clearance are functions of its two end positions and of the bodies near it. A push moves
// each robot of its path into the place its parent left, so the occupied places change only
// where tails left (vacated) and at frontier nodes (new). An edge's facts are reused from the
// edge between the same two places last time (the robots standing there then) when no vacated
// or new place lies within kNearChanged * r of it: line of sight depends only on bodies within r
// of the segment (exact rule in geometry/sensing.hpp), the push rule only on bodies within 2r,
// swept clearance only on the endpoints. The nearness test is plain double arithmetic with a
// whole r of slack, so it can only recompute too much. Decisions are therefore identical to
// recomputing everything (tested).
namespace {
constexpr double kNearChanged = 3.0;
constexpr std::uint8_t kLos = 1, kClear = 2, kPush = 4;

// Two int compares: std::array's == calls memcmp here, a few percent of a one-push step.
bool same_edge(const std::array<int, 2>& x, const std::array<int, 2>& y) {
  return x[0] == y[0] && x[1] == y[1];
}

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
void EdgeFacts<D>::detect_moves(std::span<const Vec<D>> pos) {
  const std::size_t n = pos.size();
  have_prev = prev_pos.size() == n && cx.num_vertices() == static_cast<int>(n);
  moved_now.assign(n, have_prev ? 0 : 1);
  origin.assign(n, -1);
  changed_pts.clear();
  num_moved = have_prev ? 0 : n;
  if (!have_prev) return;
  old_places.clear();
  for (std::size_t i = 0; i < n; ++i) {
    if (pos[i] == prev_pos[i]) {
      origin[i] = static_cast<int>(i);
      continue;
    }
    moved_now[i] = 1;
    ++num_moved;
    old_places.push_back(static_cast<int>(i));
  }
  // Who stood where each mover now stands (exact coordinates: a path robot takes its parent's
  // place); the places nobody took were vacated.
  const auto was_at = [&](int a) -> const Vec<D>& { return prev_pos[static_cast<std::size_t>(a)]; };
  std::sort(old_places.begin(), old_places.end(),
            [&](int a, int b) { return coords_less<D>(was_at(a), was_at(b)); });
  place_taken.assign(old_places.size(), 0);
  for (std::size_t i = 0; i < n; ++i) {
    if (!moved_now[i]) continue;
    const Vec<D>& p = pos[i];
    const auto it = std::lower_bound(old_places.begin(), old_places.end(), p,
                                     [&](int a, const Vec<D>& q) { return coords_less<D>(was_at(a), q); });
    if (it != old_places.end() && prev_pos[static_cast<std::size_t>(*it)] == p) {
      origin[i] = *it;
      place_taken[static_cast<std::size_t>(it - old_places.begin())] = 1;
    } else {
      changed_pts.push_back(p);
    }
  }
  for (std::size_t k = 0; k < old_places.size(); ++k)
    if (!place_taken[k]) changed_pts.push_back(prev_pos[static_cast<std::size_t>(old_places[k])]);
}

template <int D>
void EdgeFacts<D>::update_complex(const StepView<D>& s) {
  // Incremental while few moved (a push moves one path); rebuilding is cheaper past that.
  cx.set_triangles(false);  // nothing here reads them (nor the tetrahedra)
  if (have_prev && num_moved * 8 < s.pos.size()) cx.update(s.pos, moved_now);
  else cx.rebuild(s.pos, s.def.R);
  mark_dirty();
}

// changed_ridges: the ridges whose fence verdict can change (topology/fences.hpp), a much
// smaller set than the ridges with a vertex next to a mover.
template <int D>
void EdgeFacts<D>::mark_dirty() {
  changed_ridges.clear();
  if (!have_prev) return;
  ridges_to_recompute<D>(cx, moved_now, prev_edges, changed_ridges);
}

template <int D>
void EdgeFacts<D>::classify_edges(const StepView<D>& s, const PointGrid<D>& bodies) {
  const std::span<const Vec<D>> pos = s.pos;
  const auto& edges = cx.edges();
  const std::size_t m = edges.size();
  // prev_index[e]: the edge between the same two places last time, else -1 (a new place).
  // reuse[e]: 2 = every fact, 1 = swept clearance only, 0 = nothing.
  prev_index.assign(m, -1);
  reuse.assign(m, 0);
  std::size_t q = 0;
  for (std::size_t e = 0; e < m && have_prev; ++e) {
    const auto& ed = edges[e];
    const int a = origin[static_cast<std::size_t>(ed[0])], b = origin[static_cast<std::size_t>(ed[1])];
    if (a < 0 || b < 0) continue;
    if (!moved_now[static_cast<std::size_t>(ed[0])] && !moved_now[static_cast<std::size_t>(ed[1])]) {
      while (q < prev_edges.size() && prev_edges[q] < ed) ++q;
      if (q < prev_edges.size() && same_edge(prev_edges[q], ed)) prev_index[e] = static_cast<std::int64_t>(q);
    } else {
      const std::array<int, 2> was{std::min(a, b), std::max(a, b)};
      const auto it = std::lower_bound(prev_edges.begin(), prev_edges.end(), was);
      if (it != prev_edges.end() && same_edge(*it, was)) prev_index[e] = it - prev_edges.begin();
    }
    if (prev_index[e] >= 0) reuse[e] = 2;
  }
  // An edge within near of a changed place keeps only its swept clearance. Such an edge (length
  // <= R) has both ends within R + near of the place: scan the edges of the robots there, from
  // the few changed places, instead of testing every edge.
  const double near = kNearChanged * s.robot.radius;
  const double near2 = near * near;
  const Vec<D> pad = Vec<D>::Constant((s.def.R + near) * (1 + 1e-9));
  for (const Vec<D>& c : changed_pts) {
    bodies.for_each_in_box(c - pad, c + pad, [&](int i) {
      const auto nb = cx.neighbors(i);
      const int* up = std::upper_bound(nb.data(), nb.data() + nb.size(), i);
      const int first = cx.first_edge(i);
      for (const int* j = up; j != nb.data() + nb.size(); ++j) {
        const auto k = static_cast<std::size_t>(first + (j - up));
        if (reuse[k] == 2 && segment_distance2<D>(c, pos[i], pos[*j]) <= near2) reuse[k] = 1;
      }
    });
  }
}

template <int D>
void EdgeFacts<D>::sense_edges(const StepView<D>& s, const PointGrid<D>& bodies) {
  const std::span<const Vec<D>> pos = s.pos;
  const auto& edges = cx.edges();
  const std::size_t m = edges.size();
  classify_edges(s, bodies);
  flags.assign(m, 0);
  todo.clear();
  todo_edges.clear();
  for (std::size_t e = 0; e < m; ++e) {
    if (reuse[e] == 2) {
      flags[e] = prev_flags[static_cast<std::size_t>(prev_index[e])];
    } else {
      todo.push_back(static_cast<std::int64_t>(e));
      todo_edges.push_back(edges[e]);
    }
  }
  s.env.sensing(pos, todo_edges, los);
  const double r2 = 2 * s.robot.radius;
  // Motion-clear (obstacles) and push-clear (2r from other bodies), per recomputed edge.
#pragma omp parallel for schedule(dynamic, 64) if (todo.size() > kParallelChecks)
  for (std::int64_t t = 0; t < static_cast<std::int64_t>(todo.size()); ++t) {
    const std::size_t k = static_cast<std::size_t>(todo[static_cast<std::size_t>(t)]);
    if (!los[static_cast<std::size_t>(t)]) continue;
    const auto& ed = edges[k];
    // Swept clearance was computed last step only if the edge had sight then (flags hold
    // kClear only under kLos): an edge that regains sight needs it computed.
    const std::uint8_t prev = reuse[k] == 1 ? prev_flags[static_cast<std::size_t>(prev_index[k])] : 0;
    const bool clear = (prev & kLos) != 0 ? (prev & kClear) != 0
                                          : s.env.swept_clear(pos[ed[0]], pos[ed[1]]);
    std::uint8_t f = kLos;
    if (clear) {
      f |= kClear;
      if (!bodies.segment_near_body(pos[ed[0]], pos[ed[1]], r2, true, ed[0], ed[1])) f |= kPush;
    }
    flags[k] = f;
  }
  // Every edge is written to all three lists and kept where its flag is set: no branch on the
  // flags, which are set for about half of the edges in no pattern.
  sens_edges.resize(m);
  motion_edges.resize(m);
  push_edges.resize(m);
  sight_only.resize(m);
  std::size_t ns = 0, nm = 0, np = 0, no = 0;
  for (std::size_t e = 0; e < m; ++e) {
    const std::uint8_t f = flags[e];
    sens_edges[ns] = edges[e];
    motion_edges[nm] = edges[e];
    push_edges[np] = edges[e];
    sight_only[no] = edges[e];
    ns += (f & kLos) != 0;
    nm += (f & kClear) != 0;
    np += (f & kPush) != 0;
    no += (f & (kLos | kClear)) == kLos;
  }
  sens_edges.resize(ns);
  motion_edges.resize(nm);
  push_edges.resize(np);
  sight_only.resize(no);
  prev_pos.assign(pos.begin(), pos.end());
  prev_edges.assign(edges.begin(), edges.end());
  prev_flags.swap(flags);
}

template <int D>
int EdgeFacts<D>::build_graphs(int n) {
  // Two independent halves, each writing only its own outputs: the same results on any number
  // of threads, and about half the time on two for a large team.
  int motion_count = 0;
  // Swept clearance fails for few sensing edges (those near obstacles): the motion graph is the
  // sensing graph without them, copied in blocks.
  const bool derive = sight_only.size() * 8 < sens_edges.size();
  if (derive) sensing.assign(n, sens_edges);
#pragma omp parallel sections if (sens_edges.size() > kParallelEdges)
  {
#pragma omp section
    {
      if (!derive) sensing.assign(n, sens_edges);
      sensing_components = articulation_points(sensing, is_cut);
    }
#pragma omp section
    {
      if (derive) motion.assign_without(sensing, sight_only);
      else motion.assign(n, motion_edges);
      push.assign(n, push_edges);
      motion_count = connected_components(motion, motion_label);
    }
  }
  // The communication edges (the complex's) include the sensing edges: one sensing component
  // means one communication component.
  comm_components = sensing_components == 1 ? 1 : count_components(n, cx.edges(), comm_labels);
  return motion_count;
}

template <int D>
int EdgeFacts<D>::build_later_graphs(int n, const LaterPushContext& ctx) {
  // Two halves with their own scratch, as in build_graphs().
  int motion_count = 0;
#pragma omp parallel sections if (sens_edges.size() > kParallelEdges)
  {
#pragma omp section
    {
      counted_sensing_edges(sens_edges, ctx, later_edges);
      sensing.assign(n, later_edges);
    }
#pragma omp section
    {
      const auto unmoved = [&](const std::vector<std::array<int, 2>>& edges) {
        later_unmoved.clear();
        for (const auto& e : edges)
          if (!ctx.moved[static_cast<std::size_t>(e[0])] && !ctx.moved[static_cast<std::size_t>(e[1])])
            later_unmoved.push_back(e);
        return std::span<const std::array<int, 2>>(later_unmoved);
      };
      motion.assign(n, unmoved(motion_edges));
      push.assign(n, unmoved(push_edges));
      motion_count = connected_components(motion, motion_label);
    }
  }
  return motion_count;
}

template struct EdgeFacts<2>;
template struct EdgeFacts<3>;

}  // namespace ripsnav::planner_detail
