// The schedule rule (issue 16, "Timed schedule"): when each move of a step starts and ends. One
// deterministic function of the step-start positions and the moves, planner-free, so that every
// mode (centralized, decentralized, DDS) schedules a step the same way.
//
// The moves are placed in their sequential order. Each starts at the earliest time in
// {0} u {t_end of the moves already placed} at which its whole trajectory (standing at `from`
// until t_start, moving, standing at `to` afterwards) is exactly clear by 2r of every placed
// trajectory, of every robot not yet placed standing at its step-start position, and of every
// robot that does not move in this step (issue 16's rule); then, when that time t is not 0 and
// the candidate before it, p, conflicts, eight halvings of (p, t] keep the last clear midpoint
// (each midpoint decided exactly): a start at most (t - p)/256 after the earliest clear one of
// that window, never later than the rule's. It ends at move_end_time (geometry/motion.hpp): the
// smallest double with |to - from|^2 <= (max_speed (t_end - t_start))^2 exactly, which is
// move_duration for a start at 0. Starting after every placed move ended is the sequential push,
// so a plan that is clear when executed one move at a time always gets a clear schedule, never
// longer than the sequential one; placing a later move never changes an earlier one's times.
#pragma once
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "coordination/mission/move.hpp"
#include "geometry/motion.hpp"
#include "geometry/point_grid.hpp"

namespace ripsnav {

// Seconds from the step's start.
struct MoveTimes {
  double t_start = 0;
  double t_end = 0;
};

enum class ScheduleStatus : std::uint8_t {
  Clear,      // every body keeps 2r from every other body at every instant
  Blocked,    // the rule found no clear start for some move, not even the sequential one; it
              // got the sequential start anyway (the certificate judges the times)
  Malformed,  // a robot id out of range, a robot moving twice, or a move not starting at its
              // robot's step-start position: every move got its sequential times
};
const char* to_string(ScheduleStatus s);  // "clear", "blocked", "malformed"

struct Schedule {
  ScheduleStatus status = ScheduleStatus::Clear;
  std::vector<MoveTimes> times;  // one per move, in the moves' order
  double makespan = 0;           // the largest t_end (0 without moves)
  // Meaningful only when status != Clear: the first such move, and the robot it comes closer
  // than 2r to (Blocked) or its own robot id (Malformed).
  std::size_t move = 0;
  int other = 0;
};

// Reusable scheduler: keeps its buffers between steps. Not thread-safe.
template <int D>
class Scheduler {
 public:
  // start: every robot's step-start position (failed robots included); moves in sequential
  // order, at most one per robot. r >= 0 and max_speed > 0, both finite.
  Schedule schedule(std::span<const Vec<D>> start, std::span<const Move<D>> moves, double r,
                    double max_speed);
  // Writes the moves' t_start / t_end as the mission runs them: the rule above (concurrent) or
  // one after another (sequential, the thesis's push). Returns the step's length.
  double set_times(std::span<const Vec<D>> start, std::span<Move<D>> moves, double r,
                   double max_speed, bool concurrent);

 private:
  struct Placed {
    TimedMove<D> m;
    int robot = 0;
  };
  struct Conflict {
    int robot = 0;
  };
  std::optional<Conflict> static_conflict(std::span<const Vec<D>> start, const Move<D>& mv,
                                          double c) const;
  // The earliest clear start, or the conflict at the latest candidate that matters.
  struct Start {
    double t = 0;
    std::optional<Conflict> conflict;
  };
  Start earliest_start(const Move<D>& mv, double c, double max_speed);

  PointGrid<D> grid_;
  std::vector<std::uint8_t> placed_robot_;  // per robot: its move is placed (or is the current)
  std::vector<Placed> placed_;
  std::vector<double> ends_;  // t_end of the placed moves, ascending
  std::vector<int> near_;     // placed moves whose boxes come within 2r of the current one
};

template <int D>
Schedule schedule_moves(std::span<const Vec<D>> start, std::span<const Move<D>> moves, double r,
                        double max_speed) {
  return Scheduler<D>().schedule(start, moves, r, max_speed);
}

}  // namespace ripsnav
