// One straight-line motion of one robot, the unit of a push (thesis Sec. 4.3), with its place in
// the step's timed schedule (coordination/mission/schedule.hpp).
#pragma once
#include "geometry/types.hpp"

namespace ripsnav {

template <int D>
struct Move {
  int robot = -1;
  Vec<D> from = Vec<D>::Zero();
  Vec<D> to = Vec<D>::Zero();
  int push = 0;  // which push of the step (0 = the first)
  // Seconds from the step's start: the robot stands at `from` until t_start, moves at constant
  // speed and stands at `to` from t_end on. Set by the mission runner's schedule (0 until then).
  double t_start = 0;
  double t_end = 0;
};

}  // namespace ripsnav
