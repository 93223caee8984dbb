#include "coordination/planner/feasibility.hpp"

#include <algorithm>

#include "geometry/assert.hpp"
#include "geometry/predicates.hpp"

namespace ripsnav::planner_detail {

template <int D>
void Feasibility<D>::note_moves(std::span<const std::uint8_t> moved_now, bool have_prev,
                               std::span<const int> origin) {
  ++plan_no;
  if (!have_prev) {
    last_moved.assign(moved_now.size(), plan_no);
    prev_moved.assign(moved_now.size(), plan_no);
    taker.assign(moved_now.size(), -1);
    return;
  }
  for (std::size_t i = 0; i < moved_now.size(); ++i) {
    if (!moved_now[i]) continue;
    prev_moved[i] = last_moved[i];
    last_moved[i] = plan_no;
    taker[i] = -1;
  }
  // A mover at a place another robot left took it (that robot moved too, in this plan).
  for (std::size_t i = 0; i < origin.size(); ++i) {
    const int o = origin[i];
    if (moved_now[i] && o >= 0 && o != static_cast<int>(i)) taker[static_cast<std::size_t>(o)] = static_cast<int>(i);
  }
}

template <int D>
Reject Feasibility<D>::feasible(const StepView<D>& s, const CsrGraph& sensing,
                                const Candidate<D>& c, std::vector<int>& viewers,
                                Blocked* by, std::span<const std::uint8_t> moved) const {
  const std::span<const Vec<D>> pos = s.pos;
  const double r = s.robot.radius;
  if (!s.env.body_fits(c.p)) return Reject::Obstacle;
  if (const int k = bodies.closer_than(c.p, 2 * r); k >= 0) {
    if (by) by->a = k;
    return Reject::BodyOverlap;
  }
  // Theorem 1 needs the tree's edges to survive: no sensing segment may touch the new body.
  if (cuts_sensing(pos, sensing, c.p, by, relay ? &s : nullptr)) return Reject::CutsSensingEdge;
  viewers.clear();
  for (const int v : c.key.simplex) {
    if (v < 0 || (!moved.empty() && moved[static_cast<std::size_t>(v)])) continue;
    if (!s.env.swept_clear(pos[v], c.p)) continue;
    if (bodies.segment_near_body(pos[v], c.p, r, false, v, -1)) continue;
    viewers.push_back(v);
  }
  return viewers.empty() ? Reject::NotVisible : Reject::None;
}

// Any cutting segment decides the Reject; which one is recorded may differ between the scan and
// the index, and a kept verdict only reuses an edge that still cuts p (feasible_vertex).
template <int D>
bool Feasibility<D>::senses_node(const StepView<D>& s, int v, const Vec<D>& p) const {
  const Vec<D>& a = s.pos[static_cast<std::size_t>(v)];
  // Within R - r: a body touching the segment is then within R of a (one an agent hears).
  return compare_distance<D>(a, p, s.def.R - s.robot.radius) != Sign::Positive && s.env.sight_clear(a, p) &&
         !bodies.segment_near_body(a, p, s.robot.radius, false, v, -1);
}

template <int D>
bool Feasibility<D>::cuts_sensing(std::span<const Vec<D>> pos, const CsrGraph& sensing,
                                  const Vec<D>& p, Blocked* by, const StepView<D>* relay_view) const {
  RIPSNAV_ASSERT(seg_graph_ == &sensing && seg_pos_ == pos.data(),
                 "index_sensing() was called for this graph and these positions");
  const double r = seg_r_;
  const auto cuts = [&](int v, int w) {
    const Vec<D>& a = pos[static_cast<std::size_t>(v)];
    const Vec<D>& b = pos[static_cast<std::size_t>(w)];
    if (surely_far_from_segment<D>(p, a, b, r)) return false;
    if (compare_point_segment_distance<D>(p, a, b, r) == Sign::Positive) return false;
    if (relay_view != nullptr && senses_node(*relay_view, v, p) && senses_node(*relay_view, w, p))
      return false;
    if (by) {
      by->a = v;
      by->b = w;
    }
    return true;
  };
  if (!seg_indexed_ && scan_budget_ > 0) {
    // A segment of length <= R within r of p has an end within R/2 + r of p: scan the sensing
    // edges of the robots in that box (each edge may be seen from both ends).
    bool found = false;
    const Vec<D> m = Vec<D>::Constant(0.5 * seg_R_ + r);
    bodies.for_each_in_box(p - m, p + m, [&](int v) {
      if (found) return;
      const auto nb = sensing.neighbors(v);
      scan_budget_ -= static_cast<std::int64_t>(nb.size()) + 1;
      for (const int w : nb)
        if (!found && cuts(v, w)) found = true;
    });
    return found;
  }
  if (!seg_indexed_) {
    segments_.build(pos, sensing, r, 0.5 * seg_R_);
    seg_indexed_ = true;
  }
  for (const auto& e : segments_.near(p))
    if (cuts(e[0], e[1])) return true;
  return false;
}

// feasible() for a kept vertex or edge candidate, reusing an earlier verdict while what decided
// it stands: an obstacle always; a body while a robot stands at its place; a sensing edge while
// robots stand at both end places and it is still an edge, once no body has come within 2r (that
// test comes first in feasible()).
// The same Reject as feasible() every time.
template <int D>
Reject Feasibility<D>::feasible_kept(const StepView<D>& s, const CsrGraph& sensing,
                                     const Candidate<D>& c, Blocked& m, std::vector<int>& viewers,
                                     std::span<const std::uint8_t> moved) {
  if (known_blocked(m)) return m.reason;
  if (m.reason == Reject::CutsSensingEdge && edge_ends_stand(m) &&
      !bodies.any_closer_than(c.p, 2 * s.robot.radius)) {
    const auto nb = sensing.neighbors(m.a);
    if (std::binary_search(nb.begin(), nb.end(), m.b)) return m.reason;
  }
  Blocked by;
  by.reason = feasible(s, sensing, c, viewers, &by, moved);
  by.made = plan_no;
  m = by.reason == Reject::Obstacle || by.reason == Reject::BodyOverlap ||
              by.reason == Reject::CutsSensingEdge
          ? by
          : Blocked{};
  return by.reason;
}

template struct Feasibility<2>;
template struct Feasibility<3>;

}  // namespace ripsnav::planner_detail
