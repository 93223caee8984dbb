#include "coordination/planner/push.hpp"

#include "geometry/predicates.hpp"

namespace ripsnav::planner_detail {

template <int D>
void PushCheck<D>::path_moves(const StepView<D>& s, const std::vector<int>& path, const Vec<D>& f,
                              std::vector<Move<D>>& moves) {
  moves.clear();
  for (std::size_t k = path.size(); k-- > 0;) {
    Move<D> mv;
    mv.robot = path[k];
    mv.from = s.pos[mv.robot];
    mv.to = k + 1 == path.size() ? f : s.pos[path[k + 1]];
    moves.push_back(mv);
  }
}

template <int D>
void PushCheck<D>::begin_tree(std::size_t n) {
  if (stamp_.size() != n || tree_ == UINT32_MAX) {
    stamp_.assign(n, 0);
    clear_.assign(n, 0);
    tree_ = 0;
  }
  ++tree_;
}

// One move of the sequential push, with the bodies it meets (see begin_tree()).
template <int D>
bool PushCheck<D>::move_clear(const StepView<D>& s, const PointGrid<D>& bodies, int v, int p,
                              const Vec<D>& f) const {
  const double r2 = 2 * s.robot.radius;
  const Vec<D>& from = s.pos[v];
  const Vec<D>& to = p < 0 ? f : s.pos[p];
  if (!s.env.swept_clear(from, to)) return false;
  if (bodies.segment_near_body(from, to, r2, true, v, p)) return false;
  return p < 0 || compare_point_segment_distance<D>(f, from, to, r2) != Sign::Negative;
}

template <int D>
bool PushCheck<D>::tree_path_clear(const StepView<D>& s, const PointGrid<D>& bodies,
                                   const std::vector<int>& parent, int v, const Vec<D>& f) {
  chain_.clear();
  int u = v;
  for (; u >= 0 && stamp_[static_cast<std::size_t>(u)] != tree_; u = parent[static_cast<std::size_t>(u)])
    chain_.push_back(u);
  bool ok = u < 0 || clear_[static_cast<std::size_t>(u)] != 0;
  for (std::size_t k = chain_.size(); k-- > 0;) {
    const int w = chain_[k];
    ok = ok && move_clear(s, bodies, w, parent[static_cast<std::size_t>(w)], f);
    stamp_[static_cast<std::size_t>(w)] = tree_;
    clear_[static_cast<std::size_t>(w)] = ok ? 1 : 0;
  }
  return ok;
}

template struct PushCheck<2>;
template struct PushCheck<3>;

}  // namespace ripsnav::planner_detail
