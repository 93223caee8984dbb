// One straight-line motion of one robot, the unit of the sequential push (thesis Sec. 4.3).
#pragma once
#include "geometry/types.hpp"

namespace ripsnav {

template <int D>
struct Move {
  int robot = -1;
  Vec<D> from = Vec<D>::Zero();
  Vec<D> to = Vec<D>::Zero();
};

}  // namespace ripsnav
