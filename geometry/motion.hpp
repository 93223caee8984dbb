// Exact predicates on timed straight-line motions (the timed schedule of a step, issue 16): the
// separation of two moving bodies over a time interval, and move durations that respect a speed
// bound exactly. The implementation (motion_exact.cpp) never samples in time and never takes a
// square root in a decision: interval arithmetic first, CGAL::Exact_rational when it cannot tell.
#pragma once
#include <algorithm>
#include <cmath>

#include "geometry/types.hpp"

namespace ripsnav {

// A body stands at `from` for t <= t0, moves along [from, to] at constant speed during [t0, t1]
// and stands at `to` for t >= t1. Valid motions have finite values, t0 <= t1, and from == to
// when t0 == t1 (standing still).
template <int D>
struct TimedMove {
  Vec<D> from = Vec<D>::Zero();
  Vec<D> to = Vec<D>::Zero();
  double t0 = 0;
  double t1 = 0;
};

// Position at time t, rounded (for rendering and messages, never for a decision).
template <int D>
Vec<D> position_at(const TimedMove<D>& m, double t) {
  if (t <= m.t0) return m.from;
  if (t >= m.t1) return m.to;
  return m.from + ((t - m.t0) / (m.t1 - m.t0)) * (m.to - m.from);
}

// A filter, not a decision: true only when the boxes of the two segments are more than c apart
// on some axis, which implies that the bodies stay more than c apart at every instant. Exact:
// rounding is monotone and c is a double, so fl(x - y) > c implies x - y > c.
template <int D>
bool motion_boxes_apart(const TimedMove<D>& a, const TimedMove<D>& b, double c) {
  for (int i = 0; i < D; ++i) {
    const double alo = std::min(a.from[i], a.to[i]), ahi = std::max(a.from[i], a.to[i]);
    const double blo = std::min(b.from[i], b.to[i]), bhi = std::max(b.from[i], b.to[i]);
    if (blo - ahi > c || alo - bhi > c) return true;
  }
  return false;
}

// sign(min over t in [lo, hi] of |pa(t) - pb(t)| - c), exact. c >= 0 finite, lo finite,
// hi >= lo and possibly +infinity (then the final standing positions count for all later times).
// Zero means the bodies touch at distance exactly c, which the rule "no two bodies closer than
// 2r" counts as clear.
template <int D>
Sign compare_motion_separation(const TimedMove<D>& a, const TimedMove<D>& b, double c, double lo,
                               double hi);

// The closest approach of the two motions over [lo, hi], found exactly and then rounded: the
// earliest instant of the minimum distance, and that distance. For violation messages.
struct ClosestApproach {
  double t = 0;
  double distance = 0;
};
template <int D>
ClosestApproach closest_approach(const TimedMove<D>& a, const TimedMove<D>& b, double lo,
                                 double hi);

// sign(|to - from| - max_speed * |t1 - t0|), exact (compared squared). Not Positive means the
// motion respects the speed bound. Any finite values (a jump with t0 == t1 gives Positive).
template <int D>
Sign compare_move_speed(const TimedMove<D>& m, double max_speed);

// The smallest double t_end >= t_start with |to - from|^2 <= (max_speed (t_end - t_start))^2
// exactly, found by nextafter steps from the rounded t_start + |to - from| / max_speed.
// max_speed > 0 finite; the result must be finite.
template <int D>
double move_end_time(const Vec<D>& from, const Vec<D>& to, double max_speed, double t_start);

// A move's duration: move_end_time(from, to, max_speed, 0), the smallest double t with
// |to - from|^2 <= (max_speed t)^2 exactly.
template <int D>
double move_duration(const Vec<D>& from, const Vec<D>& to, double max_speed) {
  return move_end_time<D>(from, to, max_speed, 0.0);
}

}  // namespace ripsnav
