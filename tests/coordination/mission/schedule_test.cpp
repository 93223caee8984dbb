// The schedule rule: hand-built chains (a U-turn, a robot entering a spot still being left,
// independent moves, order), the statuses for plans the rule cannot place, and seeded random
// pushes checked against a brute-force re-implementation of the rule and for pairwise clearance
// in continuous time. 2D and 3D.
#include "coordination/mission/schedule.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <ostream>
#include <vector>

#include "geometry/predicates.hpp"
#include "geometry/rng.hpp"

namespace ripsnav {
void PrintTo(ScheduleStatus s, std::ostream* os) { *os << to_string(s); }
}  // namespace ripsnav

namespace ripsnav {
namespace {

constexpr double kInf = HUGE_VAL;

template <int D>
TimedMove<D> timed(const Move<D>& m, const MoveTimes& t) {
  return TimedMove<D>{m.from, m.to, t.t_start, t.t_end};
}

template <int D>
std::vector<Move<D>> moves_of(const std::vector<Vec<D>>& start,
                              const std::vector<std::pair<int, Vec<D>>>& to) {
  std::vector<Move<D>> m;
  for (const auto& [robot, p] : to) m.push_back({robot, start[static_cast<std::size_t>(robot)], p});
  return m;
}

// Every pair of movers, and every mover against every robot that does not move, keeps c.
template <int D>
bool all_clear(const std::vector<Vec<D>>& start, const std::vector<Move<D>>& moves,
               const Schedule& s, double c) {
  std::vector<std::uint8_t> moving(start.size(), 0);
  for (const Move<D>& m : moves) moving[static_cast<std::size_t>(m.robot)] = 1;
  for (std::size_t i = 0; i < moves.size(); ++i) {
    for (std::size_t j = i + 1; j < moves.size(); ++j)
      if (compare_motion_separation<D>(timed(moves[i], s.times[i]), timed(moves[j], s.times[j]), c,
                                       0, kInf) == Sign::Negative)
        return false;
    for (std::size_t k = 0; k < start.size(); ++k)
      if (!moving[k] && compare_point_segment_distance<D>(start[k], moves[i].from, moves[i].to,
                                                          c) == Sign::Negative)
        return false;
  }
  return true;
}

// Sequential times: each move starts when the previous one ended.
template <int D>
double sequential_makespan(const std::vector<Move<D>>& moves, double v) {
  double t = 0;
  for (const Move<D>& m : moves) t = move_end_time<D>(m.from, m.to, v, t);
  return t;
}

// Whether a move started at t (at full speed) stays `c` clear of a placed motion.
template <int D>
bool clear_at(const Move<D>& m, double t, const TimedMove<D>& other, double c, double v = 1) {
  return compare_motion_separation<D>(TimedMove<D>{m.from, m.to, t, move_end_time<D>(m.from, m.to, v, t)},
                                      other, c, 0, kInf) != Sign::Negative;
}

// r = 0.5: bodies must stay 1 apart. A U-shaped chain tail (2,0) -> middle (0,0) -> head
// (0,1.2) -> frontier (2,1.2). At once, the middle robot comes within 0.85 of the head, so it
// waits: it is clear at the head's end (t = 2), and the bisection of (0, 2] in 8 halvings finds
// 0.21875 = 28 * 2/256 (conflict at 27 * 2/256). The middle is then gone from (0,0) early enough
// for the tail to start at 0.
TEST(Schedule, ChainUTurnDelaysAStart) {
  const std::vector<Vec2> start = {Vec2(0, 1.2), Vec2(0, 0), Vec2(2, 0)};
  const auto moves = moves_of<2>(start, {{0, Vec2(2, 1.2)}, {1, start[0]}, {2, start[1]}});
  const auto at0 = [&](std::size_t k) {
    return TimedMove<2>{moves[k].from, moves[k].to, 0,
                        move_duration<2>(moves[k].from, moves[k].to, 1)};
  };
  ASSERT_EQ(compare_motion_separation<2>(at0(0), at0(1), 1, 0, kInf), Sign::Negative);
  const Schedule s = schedule_moves<2>(start, moves, 0.5, 1);
  EXPECT_EQ(s.status, ScheduleStatus::Clear);
  ASSERT_EQ(s.times.size(), 3u);
  EXPECT_EQ(s.times[0].t_start, 0);
  EXPECT_EQ(s.times[0].t_end, 2);
  EXPECT_EQ(s.times[1].t_start, 0.21875);
  EXPECT_TRUE(clear_at<2>(moves[1], 0.21875, at0(0), 1));
  EXPECT_FALSE(clear_at<2>(moves[1], 0.2109375, at0(0), 1));
  EXPECT_EQ(s.times[1].t_end, move_end_time<2>(start[1], start[0], 1, 0.21875));
  EXPECT_NEAR(s.times[1].t_end, 1.41875, 1e-15);
  EXPECT_EQ(s.times[2].t_start, 0);
  EXPECT_EQ(s.times[2].t_end, 2);
  EXPECT_EQ(s.makespan, 2);
  EXPECT_LT(s.makespan, sequential_makespan<2>(moves, 1));
  EXPECT_TRUE(all_clear<2>(start, moves, s, 1));
}

// Robot 0 leaves (0,0) upwards for 3 s; robot 1 enters it from (1.2,0). Started together they
// come within 0.85, so robot 1 waits: clear at robot 0's t_end (3, not the far, longer move's 10)
// and bisected in (0, 3] to 0.22265625 = 19 * 3/256.
TEST(Schedule, EnteringASpotWaitsUntilItIsLeft) {
  const std::vector<Vec2> start = {Vec2(0, 0), Vec2(1.2, 0), Vec2(100, 0)};
  const auto moves = moves_of<2>(start, {{0, Vec2(0, 3)}, {2, Vec2(100, 10)}, {1, start[0]}});
  const Schedule s = schedule_moves<2>(start, moves, 0.5, 1);
  EXPECT_EQ(s.status, ScheduleStatus::Clear);
  EXPECT_EQ(s.times[0].t_start, 0);
  EXPECT_EQ(s.times[0].t_end, 3);
  EXPECT_EQ(s.times[1].t_start, 0);
  EXPECT_EQ(s.times[1].t_end, 10);
  EXPECT_EQ(s.times[2].t_start, 0.22265625);
  EXPECT_FALSE(clear_at<2>(moves[2], 0.2109375, timed(moves[0], s.times[0]), 1));
  EXPECT_EQ(s.times[2].t_end, move_end_time<2>(start[1], start[0], 1, 0.22265625));
  EXPECT_TRUE(all_clear<2>(start, moves, s, 1));
  // Started at 0 it would not be clear.
  EXPECT_EQ(compare_motion_separation<2>(timed(moves[0], s.times[0]),
                                         TimedMove<2>{start[1], start[0], 0, 1.2}, 1, 0, kInf),
            Sign::Negative);
}

TEST(Schedule, FarApartMovesAllStartAtZero) {
  std::vector<Vec3> start;
  std::vector<std::pair<int, Vec3>> to;
  for (int i = 0; i < 6; ++i) {
    start.push_back(Vec3(50.0 * i, 0, 0));
    start.push_back(Vec3(50.0 * i, 30, 0));  // a robot that stays
    to.push_back({2 * i, Vec3(50.0 * i + 3, 4, 0)});
  }
  const auto moves = moves_of<3>(start, to);
  const Schedule s = schedule_moves<3>(start, moves, 0.5, 2);
  EXPECT_EQ(s.status, ScheduleStatus::Clear);
  for (const MoveTimes& t : s.times) {
    EXPECT_EQ(t.t_start, 0);
    EXPECT_EQ(t.t_end, 2.5);
  }
  EXPECT_EQ(s.makespan, 2.5);
}

// Two crossing moves: whichever comes first in the sequential order goes first.
TEST(Schedule, SequentialOrderDecidesWhoWaits) {
  const std::vector<Vec2> start = {Vec2(0, 0), Vec2(5, -5)};
  const auto ab = moves_of<2>(start, {{0, Vec2(10, 0)}, {1, Vec2(5, 5)}});
  const auto ba = moves_of<2>(start, {{1, Vec2(5, 5)}, {0, Vec2(10, 0)}});
  const Schedule s = schedule_moves<2>(start, ab, 0.5, 1), t = schedule_moves<2>(start, ba, 0.5, 1);
  EXPECT_EQ(s.status, ScheduleStatus::Clear);
  EXPECT_EQ(t.status, ScheduleStatus::Clear);
  // The second waits until the first has crossed: clear at its end (10), bisected in (0, 10]
  // to 1.4453125 = 37 * 10/256, whichever goes first.
  EXPECT_EQ(s.times[0].t_start, 0);
  EXPECT_EQ(s.times[1].t_start, 1.4453125);
  EXPECT_EQ(t.times[0].t_start, 0);
  EXPECT_EQ(t.times[1].t_start, 1.4453125);
  EXPECT_EQ(s.makespan, 11.4453125);
  // Placing a later move never changes the earlier ones.
  const Schedule first = schedule_moves<2>(start, std::span(ab).first(1), 0.5, 1);
  EXPECT_EQ(first.times[0].t_end, s.times[0].t_end);
}

TEST(Schedule, StandingStillTakesNoTime) {
  const std::vector<Vec2> start = {Vec2(0, 0), Vec2(3, 0)};
  const auto moves = moves_of<2>(start, {{1, start[1]}, {0, Vec2(0, 2)}});
  const Schedule s = schedule_moves<2>(start, moves, 0.5, 1);
  EXPECT_EQ(s.status, ScheduleStatus::Clear);
  EXPECT_EQ(s.times[0].t_start, 0);
  EXPECT_EQ(s.times[0].t_end, 0);
  EXPECT_EQ(s.times[1].t_start, 0);
  EXPECT_EQ(s.times[1].t_end, 2);
}

// A move through a robot that stays, or into a robot not placed yet: no start helps. The move
// gets the sequential start and the status names the first such move and the robot.
TEST(Schedule, BlockedMovesGetTheSequentialStart) {
  const std::vector<Vec2> start = {Vec2(0, 0), Vec2(5, 0.5), Vec2(20, 0), Vec2(22, 0)};
  const auto moves = moves_of<2>(start, {{0, Vec2(10, 0)}, {3, start[2]}, {2, Vec2(20, 5)}});
  const Schedule s = schedule_moves<2>(start, moves, 0.5, 1);
  EXPECT_EQ(s.status, ScheduleStatus::Blocked);
  EXPECT_EQ(s.move, 0u);
  EXPECT_EQ(s.other, 1);
  EXPECT_EQ(s.times[0].t_start, 0);
  EXPECT_EQ(s.times[1].t_start, 10);  // robot 2 still stands where robot 3 goes
  EXPECT_EQ(s.times[1].t_end, 12);
  EXPECT_EQ(s.times[2].t_start, 0);
  const Schedule t = schedule_moves<2>(start, std::span(moves).subspan(1), 0.5, 1);
  EXPECT_EQ(t.status, ScheduleStatus::Blocked);
  EXPECT_EQ(t.move, 0u);
  EXPECT_EQ(t.other, 2);
  EXPECT_EQ(t.times[0].t_start, 0);
}

TEST(Schedule, MalformedMovesAreSequential) {
  const std::vector<Vec2> start = {Vec2(0, 0), Vec2(10, 0)};
  const std::vector<std::vector<Move<2>>> bad = {
      {{0, Vec2(0, 0), Vec2(1, 0)}, {0, Vec2(1, 0), Vec2(2, 0)}},    // robot 0 moves twice
      {{1, Vec2(10, 0), Vec2(10, 1)}, {0, Vec2(0, 1), Vec2(0, 2)}},  // not from its start
      {{1, Vec2(10, 0), Vec2(10, 1)}, {2, Vec2(5, 5), Vec2(5, 6)}},  // no robot 2
  };
  for (const auto& moves : bad) {
    const Schedule s = schedule_moves<2>(start, moves, 0.5, 1);
    EXPECT_EQ(s.status, ScheduleStatus::Malformed);
    EXPECT_EQ(s.move, 1u);
    EXPECT_EQ(s.other, moves[1].robot);
    EXPECT_EQ(s.times[0].t_start, 0);
    EXPECT_EQ(s.times[1].t_start, s.times[0].t_end);
    EXPECT_EQ(s.makespan, s.times[1].t_end);
  }
}

// ---- random pushes ----

template <int D>
Vec<D> random_direction(Rng& g) {
  while (true) {
    Vec<D> v;
    for (int i = 0; i < D; ++i) v[i] = g.uniform(-1, 1);
    const double n = v.norm();
    if (n > 0.1 && n <= 1) return v / n;
  }
}

// Robots on a few paths, each shifted like a push (every robot moves to where its predecessor
// stood, the head to a free frontier point), plus robots that stay. Turns up to about 150
// degrees make U-turns; every point keeps 1.02 (2r = 1) from every other.
template <int D>
struct RandomStep {
  std::vector<Vec<D>> start;
  std::vector<Move<D>> moves;
};

template <int D>
RandomStep<D> random_step(Rng& g) {
  std::vector<Vec<D>> pts;
  auto is_free = [&](const Vec<D>& p) {
    for (const Vec<D>& q : pts)
      if ((p - q).norm() < 1.02) return false;
    return true;
  };
  std::vector<std::vector<int>> chains;  // point indices, frontier first
  const int nchains = 1 + static_cast<int>(g.below(3));
  for (int c = 0; c < nchains; ++c) {
    Vec<D> p = random_direction<D>(g) * g.uniform(0, 4);
    if (!is_free(p)) continue;
    std::vector<int> chain = {static_cast<int>(pts.size())};
    pts.push_back(p);
    Vec<D> dir = random_direction<D>(g);
    const int len = 2 + static_cast<int>(g.below(9));
    for (int tries = 0; static_cast<int>(chain.size()) <= len && tries < 200; ++tries) {
      const Vec<D> d = random_direction<D>(g);
      if (d.dot(dir) < -0.85) continue;  // sharper than about 150 degrees
      const Vec<D> q = pts[static_cast<std::size_t>(chain.back())] + d * g.uniform(1.05, 2.2);
      if (!is_free(q)) continue;
      chain.push_back(static_cast<int>(pts.size()));
      pts.push_back(q);
      dir = d;
    }
    if (chain.size() >= 2) chains.push_back(chain);
  }
  for (int k = 0, n = static_cast<int>(g.below(12)); k < n; ++k) {
    const Vec<D> q = random_direction<D>(g) * g.uniform(0, 9);
    if (is_free(q)) pts.push_back(q);
  }
  // Robot ids in random order; frontier points hold no robot.
  std::vector<std::uint8_t> frontier(pts.size(), 0);
  for (const auto& ch : chains) frontier[static_cast<std::size_t>(ch[0])] = 1;
  std::vector<int> robot_of(pts.size(), -1);
  RandomStep<D> s;
  for (std::size_t i = 0; i < pts.size(); ++i)
    if (!frontier[i]) s.start.push_back(pts[i]);
  std::vector<int> ids(s.start.size());
  for (std::size_t i = 0; i < ids.size(); ++i) ids[i] = static_cast<int>(i);
  for (std::size_t i = ids.size(); i > 1; --i) std::swap(ids[i - 1], ids[g.below(i)]);
  std::vector<Vec<D>> shuffled(s.start.size());
  for (std::size_t i = 0, k = 0; i < pts.size(); ++i) {
    if (frontier[i]) continue;
    robot_of[i] = ids[k];
    shuffled[static_cast<std::size_t>(ids[k++])] = pts[i];
  }
  s.start = shuffled;
  for (const auto& ch : chains)
    for (std::size_t k = 1; k < ch.size(); ++k)
      s.moves.push_back({robot_of[static_cast<std::size_t>(ch[k])],
                         pts[static_cast<std::size_t>(ch[k])],
                         pts[static_cast<std::size_t>(ch[k - 1])]});
  return s;
}

// The rule, written out directly: every candidate start, every placed trajectory, every
// standing robot (no grid, no box filter, no horizon).
template <int D>
Schedule reference_schedule(const RandomStep<D>& st, double r, double v) {
  const double c = 2 * r;
  Schedule out;
  for (std::size_t k = 0; k < st.moves.size(); ++k) {
    const Move<D>& m = st.moves[k];
    std::vector<double> cand = {0};
    for (const MoveTimes& t : out.times) cand.push_back(t.t_end);
    std::sort(cand.begin(), cand.end());
    std::vector<std::uint8_t> placed(st.start.size(), 0);
    for (std::size_t j = 0; j <= k; ++j) placed[static_cast<std::size_t>(st.moves[j].robot)] = 1;
    bool standing_clear = true;
    for (std::size_t i = 0; i < st.start.size(); ++i)
      if (!placed[i] &&
          compare_point_segment_distance<D>(st.start[i], m.from, m.to, c) == Sign::Negative)
        standing_clear = false;
    const auto clear = [&](double t) {
      const TimedMove<D> tm{m.from, m.to, t, move_end_time<D>(m.from, m.to, v, t)};
      for (std::size_t j = 0; j < k; ++j)
        if (compare_motion_separation<D>(tm, timed(st.moves[j], out.times[j]), c, 0, kInf) ==
            Sign::Negative)
          return false;
      return true;
    };
    std::optional<double> found;
    double prev = 0;  // the last distinct candidate tried (conflicting)
    for (std::size_t i = 0; i < cand.size() && standing_clear; ++i) {
      const double t = cand[i];
      if (i > 0 && t <= prev) continue;
      if (clear(t)) {
        // Eight halvings of (prev, t]: the last clear midpoint.
        double lo = prev, hi = t;
        for (int h = 0; h < 8 && i > 0; ++h) {
          const double mid = lo + 0.5 * (hi - lo);
          if (!(mid > lo && mid < hi)) break;
          (clear(mid) ? hi : lo) = mid;
        }
        found = hi;
        break;
      }
      prev = t;
    }
    if (!found && out.status == ScheduleStatus::Clear) {
      out.status = ScheduleStatus::Blocked;
      out.move = k;
    }
    const double t0 = found ? *found : cand.back();
    out.times.push_back({t0, move_end_time<D>(m.from, m.to, v, t0)});
    out.makespan = std::max(out.makespan, out.times.back().t_end);
  }
  return out;
}

// Executed one move at a time, every moving body keeps c from every other body.
template <int D>
bool sequential_clear(const RandomStep<D>& st, double c) {
  std::vector<Vec<D>> pos = st.start;
  for (const Move<D>& m : st.moves) {
    for (std::size_t i = 0; i < pos.size(); ++i)
      if (static_cast<int>(i) != m.robot &&
          compare_point_segment_distance<D>(pos[i], m.from, m.to, c) == Sign::Negative)
        return false;
    pos[static_cast<std::size_t>(m.robot)] = m.to;
  }
  return true;
}

template <int D>
void check_random_pushes(std::uint64_t seed) {
  Rng g(seed);
  Scheduler<D> reused;
  int feasible = 0, faster = 0, delayed = 0, blocked = 0;
  for (int it = 0; it < 2000 && feasible < 200; ++it) {
    const RandomStep<D> st = random_step<D>(g);
    if (st.moves.empty()) continue;
    const double r = 0.5, v = g.below(2) ? 1.0 : 0.7;
    const Schedule s = schedule_moves<D>(st.start, st.moves, r, v);
    const Schedule ref = reference_schedule<D>(st, r, v);
    ASSERT_EQ(s.times.size(), st.moves.size());
    EXPECT_EQ(s.status, ref.status) << it;
    if (s.status != ScheduleStatus::Clear) {
      EXPECT_EQ(s.move, ref.move) << it;
      ++blocked;
    }
    double sum = 0;
    bool some_delayed = false;
    for (std::size_t k = 0; k < st.moves.size(); ++k) {
      EXPECT_EQ(s.times[k].t_start, ref.times[k].t_start) << it << " move " << k;
      EXPECT_EQ(s.times[k].t_end, ref.times[k].t_end) << it << " move " << k;
      sum += move_duration<D>(st.moves[k].from, st.moves[k].to, v);
      some_delayed = some_delayed || s.times[k].t_start > 0;
    }
    const double seq = sequential_makespan<D>(st.moves, v);
    // A push that is clear executed one move at a time is a plan the planner may make: its
    // schedule must be clear, and every schedule the rule calls clear must be.
    if (sequential_clear<D>(st, 2 * r)) {
      ++feasible;
      EXPECT_EQ(s.status, ScheduleStatus::Clear) << it;
      if (s.makespan < seq) ++faster;
      if (some_delayed) ++delayed;
    }
    if (s.status == ScheduleStatus::Clear) {
      EXPECT_TRUE(all_clear<D>(st.start, st.moves, s, 2 * r)) << it;
    }
    EXPECT_LE(s.makespan, seq) << it;
    // The end times are rounded up per move, so the sequential chain may exceed the plain sum
    // of durations by a few ulps per move.
    EXPECT_LE(seq, sum * (1 + 4e-16 * static_cast<double>(st.moves.size()))) << it;
    // Re-running (fresh, and on a scheduler that has seen other steps) is bit-identical.
    const Schedule again = reused.schedule(st.start, st.moves, r, v);
    ASSERT_EQ(again.times.size(), s.times.size());
    for (std::size_t k = 0; k < s.times.size(); ++k) {
      EXPECT_EQ(std::bit_cast<std::uint64_t>(again.times[k].t_start),
                std::bit_cast<std::uint64_t>(s.times[k].t_start));
      EXPECT_EQ(std::bit_cast<std::uint64_t>(again.times[k].t_end),
                std::bit_cast<std::uint64_t>(s.times[k].t_end));
    }
    // A prefix of the moves gets the same times.
    const std::size_t cut = 1 + g.below(st.moves.size());
    const Schedule prefix = schedule_moves<D>(st.start, std::span(st.moves).first(cut), r, v);
    for (std::size_t k = 0; k < cut; ++k) {
      EXPECT_EQ(prefix.times[k].t_start, s.times[k].t_start) << it;
      EXPECT_EQ(prefix.times[k].t_end, s.times[k].t_end) << it;
    }
  }
  // Not vacuous: enough feasible pushes, some blocked ones, concurrency and delayed starts.
  EXPECT_EQ(feasible, 200);
  EXPECT_GT(blocked, 0);
  EXPECT_GT(faster, feasible / 2);
  EXPECT_GT(delayed, feasible / 4);
}

TEST(Schedule, RandomPushesMatchTheRuleAndAreClear2D) { check_random_pushes<2>(71); }
TEST(Schedule, RandomPushesMatchTheRuleAndAreClear3D) { check_random_pushes<3>(72); }

}  // namespace
}  // namespace ripsnav
