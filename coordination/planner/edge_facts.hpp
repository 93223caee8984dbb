// Phase 1 of a planning step: the Rips complex and its edges' facts (sight, swept clearance, push
// clearance), reused from last step for edges that nothing moved near; from them the sensing,
// motion-clear and push-clear graphs, the sensing graph's cut vertices and the motion components.
#pragma once
#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "coordination/planner/later_push.hpp"
#include "coordination/planner/step_view.hpp"
#include "geometry/point_grid.hpp"
#include "topology/fences.hpp"
#include "topology/graph.hpp"
#include "topology/rips.hpp"

namespace ripsnav::planner_detail {

template <int D>
struct EdgeFacts {
  // The robots that moved since last step (all of them without a last step).
  void detect_moves(std::span<const Vec<D>> pos);
  // The complex on pos (updated when few moved, else rebuilt), then mark_dirty().
  void update_complex(const StepView<D>& s);
  void mark_dirty();  // changed_ridges
  // reuse[e] for every edge of the complex (needs detect_moves, update_complex; bodies: the
  // robots at s.pos).
  void classify_edges(const StepView<D>& s, const PointGrid<D>& bodies);
  // Every edge's facts, reused or recomputed (bodies: the robots at s.pos), and the edge lists;
  // the step's edges and facts become last step's.
  void sense_edges(const StepView<D>& s, const PointGrid<D>& bodies);
  // The three graphs, cut vertices of the sensing graph, motion labels, and the numbers of
  // sensing and communication components; returns the number of motion components.
  int build_graphs(int n);
  // The graphs of a later push (README, "Several pushes per step"): sensing = the edges that
  // count (ctx's nodes keep only their established lines), motion and push restricted to the
  // robots that have not moved in the step; no cut vertices (is_cut is not updated). Returns the
  // number of motion components. The edge lists keep this configuration's full facts.
  int build_later_graphs(int n, const LaterPushContext& ctx);

  RipsComplex<D> cx;
  std::vector<std::array<int, 2>> sens_edges, motion_edges, push_edges;
  std::vector<std::array<int, 2>> sight_only;  // sensing edges that are not motion-clear
  // push: motion-clear edges that also keep 2r from every other body at the current positions;
  // trees from it rarely need a push rejected (tried first, then motion).
  CsrGraph sensing, motion, push;
  std::vector<std::uint8_t> is_cut;
  std::vector<int> motion_label;
  std::vector<int> comm_labels;  // scratch of build_graphs()
  int sensing_components = 0, comm_components = 0;  // set by build_graphs()
  std::vector<std::array<int, 2>> later_edges, later_unmoved;  // scratch of build_later_graphs
  std::vector<std::uint8_t> moved_now;
  std::vector<std::array<int, D>> changed_ridges;  // mark_dirty(): ridges to recompute fences of
  bool have_prev = false;
  std::size_t num_moved = 0;

  // Last step's edges and their facts (bit 0 sight, 1 swept-clear, 2 push-clear), reused for
  // edges that nothing moved near (sense_edges()).
  std::vector<Vec<D>> prev_pos, changed_pts;  // changed_pts: vacated and new places
  std::vector<int> origin;  // [robot] who stood at its place last time (itself if unmoved), or -1
  std::vector<int> old_places;  // scratch of detect_moves: movers by their old place
  std::vector<std::uint8_t> place_taken;
  std::vector<std::array<int, 2>> prev_edges, todo_edges;
  std::vector<std::uint8_t> prev_flags, flags, reuse, los;
  std::vector<std::int64_t> prev_index, todo;
};

}  // namespace ripsnav::planner_detail
