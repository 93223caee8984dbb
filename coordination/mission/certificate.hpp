// The safety certificate: an independent re-check of every step from the positions, the moves
// and the world alone (no planner data structure is trusted or reused).
//
// Rules (r = robot radius, R = communication radius; every decision exact):
//  * bodies inside the bounds shrunk by r and at distance >= r from every obstacle;
//  * every pairwise centre distance >= 2r (exactly 2r is clean);
//  * communication graph (active robots, pairs within R inclusive) connected;
//  * sensing graph (communication edges whose closed segment meets no obstacle and no closed body
//    of any other robot, failed ones included) connected;
//  * the moves are a timed schedule from `before` to `after` (issue 16): each robot moves at most
//    once, from its `before` to its `after` position (robots without a move do not move), along
//    its straight segment at constant speed during [t_start, t_end] (0 <= t_start <= t_end,
//    finite) and stands still otherwise, with |to - from|^2 <= (max_speed (t_end - t_start))^2;
//  * every segment is swept-clear of obstacles and bounds (capsule of radius r);
//  * no two bodies come closer than 2r at any instant of the step (decided exactly in continuous
//    time: geometry/motion.hpp), movers against each other and against the robots standing.
//    The sequential push is the schedule whose moves run one after another.
// Failed robots (active flag 0) still occupy space and block sight, but are not vertices of the
// connectivity graphs. With a declared partition (a group label per robot), connectivity is
// required within each group (the subgraph induced by its active robots) instead of over all
// active robots.
//
// Check order, so the first violation is deterministic: on `after`: OutOfBounds,
// ObstacleClearance, Collision, CommDisconnected, SensingDisconnected; then MoveMismatch (robot
// ids, twice-moving robots, starts, ends, in move order); then move by move in sequential order:
// BadTiming, SpeedExceeded, OutOfBounds (from, to), SweptObstacle; then SweptCollision against
// the standing robots (move order, then ascending id); then SweptCollision between two movers
// (the pair of smallest move indices). Within a check the smallest robot id (pair, group) is
// reported. certify_step does not re-check
// `before` (it was certified as the previous step's `after`).
#pragma once
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "coordination/mission/move.hpp"
#include "geometry/clearance.hpp"
#include "geometry/types.hpp"

namespace ripsnav {

enum class ViolationKind : std::uint8_t {
  CommDisconnected,
  SensingDisconnected,
  Collision,          // two bodies closer than 2r
  ObstacleClearance,  // a body closer than r to an obstacle (or its centre inside one)
  OutOfBounds,        // a body not inside the bounds
  SweptObstacle,      // a move's capsule meets an obstacle
  SweptCollision,     // a moving body comes closer than 2r to another body
  MoveMismatch,       // the moves do not lead from `before` to `after`, or a robot moves twice
  BadTiming,          // a move's times are not finite with 0 <= t_start <= t_end
  SpeedExceeded,      // a move is faster than max_speed
};
const char* to_string(ViolationKind k);

struct Violation {
  ViolationKind kind = ViolationKind::CommDisconnected;
  int step = 0;
  std::vector<int> robots;  // the robots involved, ascending (a move's robot first for Swept*)
  std::string detail;       // one line, human readable
};

enum class CertStatus : std::uint8_t { Clean, Violated };

struct CertificateResult {
  CertStatus status = CertStatus::Clean;
  Violation violation;  // meaningful only when status == Violated
  bool ok() const { return status == CertStatus::Clean; }
};

struct CertDef {
  double R = 10.0;  // communication radius, > 0
  double r = 0.5;   // robot radius, >= 0
  double max_speed = 1.0;  // > 0
  // Verdicts, edges and connectivity are kept between checks (see Certifier); true derives all of
  // them from scratch at every check (`ripsnav check` does). Same results either way.
  bool from_scratch = false;
  // K: at least one check in every K consecutive ones is from scratch, 1 <= K <= 1000.
  int full_every = 100;
};

// Per-robot flags; empty spans mean "all active" and "no declared partition".
struct TeamFlags {
  std::span<const std::uint8_t> active;  // 1 = active, 0 = failed
  std::span<const int> partition;        // group label per robot (ignored for failed robots)
};

// Reusable checker: keeps the world's sensing scene between steps. Not thread-safe (one step at a
// time); internally OpenMP-parallel with thread-count independent results.
// Incremental: it keeps its own record of earlier checks (nothing from the planner) and re-derives
// only what the robots that moved (any bit of their position changed) can have changed:
//  * clearance verdicts per robot, kept with the position they were decided at;
//  * every pair closer than 2r: the pairs without a mover stay, the movers' pairs are asked again;
//  * communication edges: the last check's edges between robots that did not move, plus the
//    movers' edges from its own grid;
//  * sight: edges that are new, have an end point that moved, or lie within r (closed, decided
//    exactly) of a mover's old or new centre are asked again; the others keep their verdict
//    (obstacles are static);
//  * connectivity: when the last check's graph was connected, the new one is connected exactly
//    when the two end points of every edge it lost are still connected; each pair is decided by a
//    bounded bidirectional search, and a full pass decides it (and words the violation) when the
//    search fails or gives up.
// A change of team size, active flags or partition, more than n/4 movers, def.from_scratch, or
// the K-th (def.full_every) check since the last full one re-derives everything. The result
// equals the from-scratch one in every case.
template <int D>
class Certifier {
 public:
  // `world` must outlive the certifier.
  Certifier(const WorldOf<D>& world, const CertDef& def);
  ~Certifier();
  Certifier(Certifier&&) noexcept;
  Certifier& operator=(Certifier&&) noexcept;

  CertificateResult configuration(int step, std::span<const Vec<D>> pos,
                                  const TeamFlags& team = {});
  CertificateResult step(int step, std::span<const Vec<D>> before, std::span<const Move<D>> moves,
                         std::span<const Vec<D>> after, const TeamFlags& team = {});

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// One-shot forms (build the sensing scene each call).
template <int D>
CertificateResult certify_configuration(const WorldOf<D>& world, const CertDef& def, int step,
                                        std::span<const Vec<D>> pos, const TeamFlags& team = {});
template <int D>
CertificateResult certify_step(const WorldOf<D>& world, const CertDef& def, int step,
                               std::span<const Vec<D>> before, std::span<const Move<D>> moves,
                               std::span<const Vec<D>> after, const TeamFlags& team = {});

// Component label per robot of the communication graph of the active robots (labels 0.. in order
// of the smallest member id), -1 for failed robots. Used to declare a partition after failures.
template <int D>
std::vector<int> communication_components(std::span<const Vec<D>> pos, double R,
                                          std::span<const std::uint8_t> active = {});

}  // namespace ripsnav
