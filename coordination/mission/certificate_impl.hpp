// The certificate's state and its checks (private to ripsnav::mission): certificate.cpp holds
// the static, schedule and standing checks, certificate_graphs.cpp the incremental
// communication and sensing graphs.
#pragma once
#include <bit>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "coordination/mission/cert_graph.hpp"
#include "coordination/mission/certificate.hpp"
#include "geometry/point_grid.hpp"
#include "geometry/sensing.hpp"

namespace ripsnav {
namespace cert_detail {

inline CertificateResult violated(ViolationKind kind, int step, std::vector<int> robots,
                                  std::string detail) {
  CertificateResult res;
  res.status = CertStatus::Violated;
  res.violation = {kind, step, std::move(robots), std::move(detail)};
  return res;
}

template <int D>
bool same_bits(const Vec<D>& a, const Vec<D>& b) {
  for (int k = 0; k < D; ++k)
    if (std::bit_cast<std::uint64_t>(a[k]) != std::bit_cast<std::uint64_t>(b[k])) return false;
  return true;
}

}  // namespace cert_detail

template <int D>
struct Certifier<D>::Impl {
  Impl(const WorldOf<D>& w, const CertDef& d)
      : world(w),
        def(d),
        scene(w, d.r, SensingDef{.range = d.R, .rebuild_every_update = true}),
        few_scene(w, d.r, SensingDef{.range = d.R}) {}
  const WorldOf<D>& world;
  CertDef def;
  // Asked about every edge (rebuilds its Embree bodies), and about the few edges near movers
  // (decides bodies with its exact grid after a small update): same answers.
  SensingScene<D> scene, few_scene;

  std::optional<CertificateResult> check_static(int step, std::span<const Vec<D>> pos,
                                                const TeamFlags& team);
  std::optional<CertificateResult> check_graphs(int step, std::span<const Vec<D>> pos,
                                                const TeamFlags& team);
  std::optional<CertificateResult> check_match(int step, std::span<const Vec<D>> before,
                                               std::span<const Move<D>> moves,
                                               std::span<const Vec<D>> after);
  std::optional<CertificateResult> check_moves(int step, std::span<const Move<D>> moves);
  std::optional<CertificateResult> check_standing(int step, std::span<const Vec<D>> before,
                                                  std::span<const Move<D>> moves);
  std::optional<CertificateResult> check_movers(int step, std::span<const Move<D>> moves);

  // First robot closer than r to an obstacle, or -1; first colliding pair (smallest i, then j).
  int first_unclear(std::span<const Vec<D>> pos, bool full);
  std::optional<Edge> first_collision(std::span<const Vec<D>> pos, bool full);
  void all_collisions(std::span<const Vec<D>> pos);
  // Communication edges into `comm`: all from the grid, or the last check's edges between robots
  // that did not move and the edges of the movers.
  void build_comm(std::span<const Vec<D>> pos, const TeamFlags& team, bool incremental);
  // Sight flags of `comm` into `los`: from the scene for every edge, or only for the edges a
  // change since the last sight check may have flipped (the others keep their verdict).
  // Incremental: also adds to sensing_removed the edges that lost sight.
  void sight_flags(std::span<const Vec<D>> pos, const TeamFlags& team, bool incremental);
  bool graphs_from_scratch(std::span<const Vec<D>> pos, const TeamFlags& team);
  void mark_near_movers(std::span<const Vec<D>> pos);
  int left_from(const Vec<D>& p) const;
  // Whether the graph `comm` (flags `keep`, or all) is connected in every group, decided locally
  // around the edges `lost` since the last check (whose graph was connected), if that is cheap.
  bool still_connected(std::span<const Vec<D>> pos, const TeamFlags& team,
                       std::span<const Edge> lost, std::span<const std::uint8_t> keep);

  std::vector<std::uint8_t> moving;  // per robot: it has a move this step
  std::vector<int> cand, order;
  std::vector<std::uint32_t> near;
  // Its own indexes (never the planner's), kept between steps: few bodies change cell.
  PointGrid<D> after_grid, before_grid, comm_grid;

  // Its own record of earlier checks, never planner data. Each part holds the positions it was
  // decided at; a part is re-derived only around the robots whose position bits changed since.
  int static_since_full = 0;  // static checks since the last one from scratch
  // Per robot: its position at its last clearance test, and the verdict.
  std::vector<Vec<D>> clear_pos;
  std::vector<std::uint8_t> clear_ok;
  // Every pair closer than 2r at coll_pos (sorted).
  bool coll_valid = false;
  std::vector<Vec<D>> coll_pos;
  std::vector<Edge> coll_pairs, coll_fresh;
  std::vector<int> coll_movers;
  std::vector<std::uint8_t> coll_moved;
  // The last check whose communication graph was connected: positions, team, sorted
  // communication edges, their sight verdicts, and whether its sensing graph was connected.
  bool seen_valid = false, seen_sensing_ok = false;
  int since_full = 0;  // graph checks since the last one from scratch
  std::vector<Vec<D>> seen_pos;
  std::vector<std::uint8_t> seen_active;
  std::vector<int> seen_partition;
  std::vector<Edge> seen_edges;
  std::vector<std::uint8_t> seen_los;
  // Per-check scratch, reused.
  std::vector<Edge> comm, fresh, comm_removed, sensing_removed, sub;
  std::vector<std::uint8_t> los, moved, suspect, sub_los;
  std::vector<int> movers, first_edge, ask, relabelled, comm_seen, fresh_seen;
  std::vector<std::size_t> left;   // the movers, by their centre at the last check
  std::vector<Vec<D>> arrived;     // the movers' centres now, sorted (scratch)
  std::vector<Vec<D>> mover_pts;   // the changed places: old or new centres, not both
  cert::LocalReach<D> reach;
};

}  // namespace ripsnav
