// Phase 3 of a planning step: whether a candidate's node fits (obstacles, bodies, sensing
// segments) and which robots of its simplex link to it; for the kept vertex candidates, the
// verdicts of earlier steps, reused while what decided them stands.
#pragma once
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "coordination/mission/step_plan.hpp"
#include "coordination/planner/candidates.hpp"
#include "coordination/planner/segment_cells.hpp"
#include "coordination/planner/step_view.hpp"
#include "geometry/point_grid.hpp"
#include "topology/graph.hpp"

namespace ripsnav::planner_detail {

template <int D>
struct Feasibility {
  // A new plan number; the robots flagged in moved_now were last seen moved in it (all of them
  // without a last step). origin[i] (EdgeFacts::origin): who stood at robot i's place last time,
  // itself if unmoved, -1 at a new place; empty: no mover took anybody's place.
  void note_moves(std::span<const std::uint8_t> moved_now, bool have_prev,
                  std::span<const int> origin = {});
  // The kept verdicts of vertex candidates: n robots' lists, none yet; robot v's list of size.
  void forget_all(std::size_t n) { deg_blocked.assign(n, {}); }
  void forget(std::size_t v, std::size_t size) { deg_blocked[v].assign(size, Blocked{}); }

  // Whether a robot stands now exactly where robot v stood in plan `made`. A verdict is about
  // places, and places persist: a push moves each path robot onto the place its parent left.
  // Follows who took v's place while each robot moved once since it arrived there (further moves
  // are not remembered: false), and rewrites (v, made) to the robot standing there now and the
  // plan it arrived in, so a chain is walked once.
  bool occupied_since(int& v, std::uint32_t& made) const {
    for (;;) {
      const auto k = static_cast<std::size_t>(v);
      if (last_moved[k] <= made) return true;
      if (prev_moved[k] > made || taker[k] < 0) return false;
      made = last_moved[k];
      v = taker[k];
    }
  }
  // The kept sensing edge of m joins two robots standing where its ends stood (m rewritten to them).
  bool edge_ends_stand(Blocked& m) const {
    int a = m.a, b = m.b;
    std::uint32_t ma = m.made, mb = m.made;
    if (!occupied_since(a, ma) || !occupied_since(b, mb)) return false;
    m = {m.reason, a, b, std::max(ma, mb)};  // both have stood there since then
    return true;
  }
  // A kept verdict that stands without any test: an obstacle, or a body at the same place.
  bool known_blocked(Blocked& m) const {
    return m.reason == Reject::Obstacle || (m.reason == Reject::BodyOverlap && occupied_since(m.a, m.made));
  }
  // What a stream may pass over (CandidateStream): known_blocked, or a sensing edge whose end
  // places are still occupied and that is still an edge of the graph given to index_sensing().
  // feasible() rejects such a candidate too, for that edge or for a body that has come within 2r
  // since, so only the reason could differ (recorded plans pass over nothing).
  bool known_rejected(Blocked& m) const {
    if (known_blocked(m)) return true;
    if (m.reason != Reject::CutsSensingEdge || !edge_ends_stand(m)) return false;
    const auto nb = seg_graph_->neighbors(m.a);
    return std::binary_search(nb.begin(), nb.end(), m.b);
  }
  bool known_rejected(int list, int index) {
    return known_rejected(deg_blocked[static_cast<std::size_t>(list)][static_cast<std::size_t>(index)]);
  }
  bool edge_known_rejected(std::size_t i) { return known_rejected(edge_blocked[i]); }

  // bodies must hold s.pos; sensing is the step's sensing graph (a later push's counted one),
  // indexed by index_sensing() at s.pos.
  // Robots flagged in `moved` (a later push: moved earlier in the step) are never viewers.
  Reject feasible(const StepView<D>& s, const CsrGraph& sensing, const Candidate<D>& c,
                  std::vector<int>& viewers, Blocked* by = nullptr,
                  std::span<const std::uint8_t> moved = {}) const;
  Reject feasible_vertex(const StepView<D>& s, const CsrGraph& sensing, const Candidate<D>& c,
                         int list, int index, std::vector<int>& viewers,
                         std::span<const std::uint8_t> moved = {}) {
    return feasible_kept(s, sensing, c,
                         deg_blocked[static_cast<std::size_t>(list)][static_cast<std::size_t>(index)],
                         viewers, moved);
  }
  // The same for the kept edge candidate Candidates::edge_found[i] (3D).
  Reject feasible_edge(const StepView<D>& s, const CsrGraph& sensing, const Candidate<D>& c,
                       std::size_t i, std::vector<int>& viewers,
                       std::span<const std::uint8_t> moved = {}) {
    return feasible_kept(s, sensing, c, edge_blocked[i], viewers, moved);
  }
  // feasible() reusing and updating the kept verdict m of c.
  Reject feasible_kept(const StepView<D>& s, const CsrGraph& sensing, const Candidate<D>& c,
                       Blocked& m, std::vector<int>& viewers, std::span<const std::uint8_t> moved);

  // The passage pass with PlannerDef::passage_relay: a sensing segment a-b within r of the node
  // does not reject it when both a and b would sense the new body (within R, clear sight, no
  // other body on the segment): the edge a-b is replaced by a-f-b (README, "Passage").
  bool relay = false;
  std::vector<std::vector<Blocked>> deg_blocked;  // per cached candidate (Candidates::deg_cache)
  std::vector<Blocked> edge_blocked;              // per Candidates::edge_found entry
  std::vector<Blocked> edge_scratch;              // Candidates::edge_degenerate's merge
  std::vector<std::uint32_t> last_moved;          // [robot] plan number it was last seen moved
  std::vector<std::uint32_t> prev_moved;          // [robot] the move before that
  std::vector<int> taker;  // [robot] who took its place in its last move, -1: nobody (vacated)
  std::uint32_t plan_no = 0;
  PointGrid<D> bodies;  // the robots at this step's positions
  // feasible()'s "does the new body cut a sensing segment" test for the sensing graph at pos,
  // which must outlive the calls. The first tests after this scan the edges of the robots near p;
  // once they have looked at about as many edges as indexing writes, the segments are indexed by cell
  // (SegmentCells). Same answers either way (a push that tests few candidates builds nothing).
  void index_sensing(std::span<const Vec<D>> pos, const CsrGraph& sensing, double r, double R) {
    seg_pos_ = pos.data();
    seg_graph_ = &sensing;
    seg_r_ = r;
    seg_R_ = R;
    seg_indexed_ = false;
    scan_budget_ = 2 * static_cast<std::int64_t>(sensing.adj.size());  // ~ the index's cell entries
  }

 private:
  bool cuts_sensing(std::span<const Vec<D>> pos, const CsrGraph& sensing, const Vec<D>& p,
                    Blocked* by, const StepView<D>* relay_view = nullptr) const;
  bool senses_node(const StepView<D>& s, int v, const Vec<D>& p) const;
  // Lazily built by the sequential search (feasible() is not called concurrently).
  mutable SegmentCells<D> segments_;
  mutable bool seg_indexed_ = false;
  mutable std::int64_t scan_budget_ = 0;  // edges the scans may still look at
  const Vec<D>* seg_pos_ = nullptr;
  const CsrGraph* seg_graph_ = nullptr;
  double seg_r_ = 0, seg_R_ = 0;
};

}  // namespace ripsnav::planner_detail
