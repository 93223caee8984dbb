#include "coordination/planner/push.hpp"

#include "geometry/predicates.hpp"

namespace ripsnav::planner_detail {

template <int D>
bool PushCheck<D>::push_clear(const StepView<D>& s, const PointGrid<D>& bodies,
                              const std::vector<int>& path, const Vec<D>& f,
                              std::vector<Move<D>>& moves) {
  const std::span<const Vec<D>> pos = s.pos;
  const double r2 = 2 * s.robot.radius;
  moves.clear();
  bool ok = true;
  for (std::size_t k = path.size(); k-- > 0 && ok;) {
    Move<D> mv;
    mv.robot = path[k];
    mv.from = pos[mv.robot];
    mv.to = k + 1 == path.size() ? f : pos[path[k + 1]];
    if (!s.env.swept_clear(mv.from, mv.to)) ok = false;
    // Bodies still at their start positions, then the ones that already arrived.
    if (ok && bodies.segment_near_body(mv.from, mv.to, r2, true, mv.robot, -1, moved)) ok = false;
    for (const Move<D>& done : moves) {
      if (!ok) break;
      if (compare_point_segment_distance<D>(done.to, mv.from, mv.to, r2) == Sign::Negative) ok = false;
    }
    moves.push_back(mv);
    moved[static_cast<std::size_t>(mv.robot)] = 1;
  }
  for (const Move<D>& mv : moves) moved[static_cast<std::size_t>(mv.robot)] = 0;
  if (!ok) moves.clear();
  return ok;
}

template struct PushCheck<2>;
template struct PushCheck<3>;

}  // namespace ripsnav::planner_detail
