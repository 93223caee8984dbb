// Phase 5 of a planning step: the sequential push of a path (tail first) checked for bodies of
// radius r against obstacles, the bodies still in place and the ones that already arrived.
#pragma once
#include <cstddef>
#include <cstdint>
#include <vector>

#include "coordination/mission/move.hpp"
#include "coordination/planner/step_view.hpp"
#include "geometry/point_grid.hpp"

namespace ripsnav::planner_detail {

template <int D>
struct PushCheck {
  // Whether pushing the path from v up a tree (parent[v] .. a root with parent -1, whose move
  // goes to f) one move after another, head first, keeps every moving body clear of obstacles
  // (swept_clear) and 2r from every other body; memoized per tree: call begin_tree() whenever
  // the tree, f or s.pos change. In the sequential push, v's move meets every robot at s.pos but v and its parent p, and f: its
  // ancestors left their places, and the robots behind them took those places again (the ones
  // that p's ancestors left, all of them but p's). So each move's check depends only on v, p
  // and f, and the tree's paths share their answers: a path is clear iff each of its moves is.
  void begin_tree(std::size_t n);
  bool tree_path_clear(const StepView<D>& s, const PointGrid<D>& bodies,
                       const std::vector<int>& parent, int v, const Vec<D>& f);
  // The moves of pushing `path` (tail first) to f, unchecked.
  static void path_moves(const StepView<D>& s, const std::vector<int>& path, const Vec<D>& f,
                         std::vector<Move<D>>& moves);
  // The head's move, v (a root of the tree) to f: the first move of every path through v.
  bool head_clear(const StepView<D>& s, const PointGrid<D>& bodies, int v, const Vec<D>& f) const {
    return move_clear(s, bodies, v, -1, f);
  }

 private:
  bool move_clear(const StepView<D>& s, const PointGrid<D>& bodies, int v, int p, const Vec<D>& f) const;
  // [robot] the tree's memo: stamp == tree_ when `clear` holds this tree's answer for the path
  // from the robot to its root.
  std::vector<std::uint32_t> stamp_;
  std::vector<std::uint8_t> clear_;
  std::uint32_t tree_ = 0;
  std::vector<int> chain_;  // scratch: the unknown part of a path, bottom up
};

}  // namespace ripsnav::planner_detail
