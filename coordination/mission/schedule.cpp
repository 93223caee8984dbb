#include "coordination/mission/schedule.hpp"

#include <algorithm>
#include <cmath>

#include "geometry/assert.hpp"
#include "geometry/predicates.hpp"

namespace ripsnav {

const char* to_string(ScheduleStatus s) {
  switch (s) {
    case ScheduleStatus::Clear:
      return "clear";
    case ScheduleStatus::Blocked:
      return "blocked";
    case ScheduleStatus::Malformed:
      return "malformed";
  }
  return "?";
}

namespace {

constexpr int kRefine = 8;  // bisection steps between a conflicting and a clear candidate

// The first move that breaks the input contract, if any.
template <int D>
std::optional<std::size_t> first_malformed(std::span<const Vec<D>> start,
                                           std::span<const Move<D>> moves,
                                           std::vector<std::uint8_t>& seen) {
  seen.assign(start.size(), 0);
  for (std::size_t k = 0; k < moves.size(); ++k) {
    const int robot = moves[k].robot;
    if (robot < 0 || static_cast<std::size_t>(robot) >= start.size()) return k;
    const auto i = static_cast<std::size_t>(robot);
    if (seen[i] || moves[k].from != start[i]) return k;
    seen[i] = 1;
  }
  return std::nullopt;
}

// One move after the other, for input the rule cannot place.
template <int D>
Schedule sequential_malformed(std::span<const Move<D>> moves, double max_speed, std::size_t bad) {
  Schedule s;
  s.status = ScheduleStatus::Malformed;
  s.move = bad;
  s.other = moves[bad].robot;
  double t = 0;
  for (const Move<D>& mv : moves) {
    const double end = move_end_time<D>(mv.from, mv.to, max_speed, t);
    s.times.push_back({t, end});
    t = end;
  }
  s.makespan = t;
  return s;
}

}  // namespace

// A robot standing still for the whole step (not moving, or not placed yet) sees the move's
// whole segment, whatever its start: the check does not depend on the time.
template <int D>
auto Scheduler<D>::static_conflict(std::span<const Vec<D>> start, const Move<D>& mv, double c) const
    -> std::optional<Conflict> {
  const Vec<D> m = Vec<D>::Constant(c);
  int found = -1;  // the smallest id, so that the report does not depend on the grid
  grid_.for_each_in_box(mv.from.cwiseMin(mv.to) - m, mv.from.cwiseMax(mv.to) + m, [&](int k) {
    if (placed_robot_[static_cast<std::size_t>(k)] || (found >= 0 && k > found)) return;
    if (compare_point_segment_distance<D>(start[static_cast<std::size_t>(k)], mv.from, mv.to, c) ==
        Sign::Negative)
      found = k;
  });
  if (found < 0) return std::nullopt;
  return Conflict{found};
}

// Only placed moves whose boxes come within c can conflict. Once every one of them has ended
// before the start, the answer no longer depends on the start (they stand at their `to` while
// this move runs, and their whole motion happened while this robot stood at `from`), so the
// candidates after the last of those ends need no test.
template <int D>
auto Scheduler<D>::earliest_start(const Move<D>& mv, double c, double max_speed) -> Start {
  const TimedMove<D> box{mv.from, mv.to, 0, 0};  // coordinates only, for the box test
  near_.clear();
  double horizon = 0;
  for (std::size_t i = 0; i < placed_.size(); ++i) {
    if (motion_boxes_apart<D>(box, placed_[i].m, c)) continue;
    near_.push_back(static_cast<int>(i));
    horizon = std::max(horizon, placed_[i].m.t1);
  }
  auto conflict_at = [&](double t) -> std::optional<Conflict> {
    const TimedMove<D> m{mv.from, mv.to, t, move_end_time<D>(mv.from, mv.to, max_speed, t)};
    for (const int i : near_) {
      const Placed& p = placed_[static_cast<std::size_t>(i)];
      if (compare_motion_separation<D>(m, p.m, c, 0, HUGE_VAL) == Sign::Negative)
        return Conflict{p.robot};
    }
    return std::nullopt;
  };
  std::optional<Conflict> last = conflict_at(0.0);
  if (!last) return {0.0, std::nullopt};
  double tried = 0;
  for (const double t : ends_) {
    if (t <= tried) continue;
    if (t > horizon) break;
    const double before = tried;
    tried = t;
    last = conflict_at(t);
    if (last) continue;
    // Clear at t, not at the candidate before: bisect the gap for an earlier clear start.
    double lo = before, hi = t;
    for (int k = 0; k < kRefine; ++k) {
      const double mid = lo + 0.5 * (hi - lo);
      if (!(mid > lo && mid < hi)) break;
      (conflict_at(mid) ? lo : hi) = mid;
    }
    return {hi, std::nullopt};
  }
  return {horizon, last};
}

template <int D>
Schedule Scheduler<D>::schedule(std::span<const Vec<D>> start, std::span<const Move<D>> moves,
                                double r, double max_speed) {
  RIPSNAV_ASSERT(std::isfinite(r) && r >= 0, "robot radius must be finite and >= 0");
  RIPSNAV_ASSERT(std::isfinite(max_speed) && max_speed > 0, "max_speed must be finite and > 0");
  if (const auto bad = first_malformed<D>(start, moves, placed_robot_))
    return sequential_malformed<D>(moves, max_speed, *bad);
  const double c = 2 * r;
  grid_.build(start, c > 0 ? c : 1.0);
  placed_robot_.assign(start.size(), 0);
  placed_.clear();
  ends_.clear();
  Schedule out;
  out.times.reserve(moves.size());
  for (std::size_t k = 0; k < moves.size(); ++k) {
    const Move<D>& mv = moves[k];
    placed_robot_[static_cast<std::size_t>(mv.robot)] = 1;  // its own start is no obstacle
    Start s;
    if (const auto hit = static_conflict(start, mv, c)) {
      s.conflict = hit;
    } else {
      s = earliest_start(mv, c, max_speed);
    }
    if (s.conflict) {
      s.t = ends_.empty() ? 0.0 : ends_.back();  // the sequential start
      if (out.status == ScheduleStatus::Clear) {
        out.status = ScheduleStatus::Blocked;
        out.move = k;
        out.other = s.conflict->robot;
      }
    }
    const double end = move_end_time<D>(mv.from, mv.to, max_speed, s.t);
    out.times.push_back({s.t, end});
    out.makespan = std::max(out.makespan, end);
    placed_.push_back({TimedMove<D>{mv.from, mv.to, s.t, end}, mv.robot});
    ends_.insert(std::upper_bound(ends_.begin(), ends_.end(), end), end);
  }
  return out;
}

template <int D>
double Scheduler<D>::set_times(std::span<const Vec<D>> start, std::span<Move<D>> moves, double r,
                               double max_speed, bool concurrent) {
  if (!concurrent) {
    double t = 0;
    for (Move<D>& mv : moves) {
      mv.t_start = t;
      mv.t_end = t = move_end_time<D>(mv.from, mv.to, max_speed, t);
    }
    return t;
  }
  const Schedule sc = schedule(start, moves, r, max_speed);
  for (std::size_t k = 0; k < moves.size(); ++k) {
    moves[k].t_start = sc.times[k].t_start;
    moves[k].t_end = sc.times[k].t_end;
  }
  return sc.makespan;
}

template class Scheduler<2>;
template class Scheduler<3>;

}  // namespace ripsnav
