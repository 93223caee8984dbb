// Certificate: hand-built violations of every kind are caught with the right robots, clean
// configurations exactly on every boundary pass, the sequential push is checked move by move
// against the current (partly moved) positions, and seeded random cases agree with brute-force
// oracles. 2D and 3D.
#include "coordination/mission/certificate.hpp"

#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <vector>

#include "coordination/mission/schedule.hpp"
#include "geometry/motion.hpp"
#include "geometry/predicates.hpp"
#include "geometry/rng.hpp"
#include "tests/geometry/box_triangles.hpp"

namespace ripsnav {
namespace {

using VK = ViolationKind;

double up(double x) { return std::nextafter(x, std::numeric_limits<double>::infinity()); }
double down(double x) { return std::nextafter(x, -std::numeric_limits<double>::infinity()); }

Polygon box(double x0, double y0, double x1, double y1) {
  return Polygon{{{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}}, {}};
}

World2 world2(std::vector<Polygon> obs = {}, Aabb2 b = Aabb2{{-100, -100}, {100, 100}}) {
  return World2::create(b, std::move(obs), "test");
}

World3 world3(std::vector<Triangle3> tris = {},
              Aabb3 b = Aabb3{{-100, -100, -100}, {100, 100, 100}}) {
  return World3::create(b, std::move(tris), "test");
}

// Closed box [lo, hi] as 12 triangles.
std::vector<Triangle3> cube(const Vec3& lo, const Vec3& hi) { return test::box_triangles(lo, hi); }

// A large open triangle in the plane z = 2 containing the disc of radius 2.5 around the z axis.
Triangle3 roof() { return {Vec3{-5, -5, 2}, Vec3{5, -5, 2}, Vec3{0, 5, 2}}; }

const CertDef kDef{10.0, 1.0};  // R = 10, r = 1

template <int D>
CertificateResult config(const WorldOf<D>& w, std::vector<Vec<D>> pos, const TeamFlags& t = {},
                         CertDef def = kDef) {
  return certify_configuration<D>(w, def, 0, pos, t);
}

// The sequential push: each move starts when the one before ended, at max_speed.
template <int D>
std::vector<Move<D>> sequential(std::vector<Move<D>> moves, double max_speed = kDef.max_speed) {
  double t = 0;
  for (Move<D>& m : moves) {
    m.t_start = t;
    m.t_end = t = move_end_time<D>(m.from, m.to, max_speed, t);
  }
  return moves;
}

// Moves without times (every t_end 0) run as the sequential push.
template <int D>
CertificateResult stepc(const WorldOf<D>& w, std::vector<Vec<D>> before, std::vector<Move<D>> moves,
                        std::vector<Vec<D>> after, int step = 1, const TeamFlags& t = {}) {
  bool untimed = true;
  for (const Move<D>& m : moves) untimed = untimed && m.t_end == 0;
  if (untimed) moves = sequential<D>(std::move(moves));
  return certify_step<D>(w, kDef, step, before, moves, after, t);
}

void expect_clean(const CertificateResult& res) {
  EXPECT_TRUE(res.ok()) << to_string(res.violation.kind) << ": " << res.violation.detail;
}

void expect_violation(const CertificateResult& res, VK kind, std::vector<int> robots,
                      int step = -1) {
  ASSERT_FALSE(res.ok()) << "expected " << to_string(kind);
  EXPECT_EQ(res.status, CertStatus::Violated);
  EXPECT_EQ(to_string(res.violation.kind), std::string(to_string(kind))) << res.violation.detail;
  EXPECT_EQ(res.violation.robots, robots) << res.violation.detail;
  if (step >= 0) {
    EXPECT_EQ(res.violation.step, step);
  }
  EXPECT_FALSE(res.violation.detail.empty());
}

// ---- static checks, 2D ----------------------------------------------------------------------

TEST(Certificate2, CleanExactlyOnEveryBoundary) {
  // Bounds shrunk by r = 1 start at 0: robot 0 sits exactly on that corner. Robot 1 is exactly
  // 2r from robot 0, robot 2 exactly R from robot 0, robot 3 exactly r from the obstacle's edge
  // x = 5 and exactly 2r from robot 1.
  const World2 w = world2({box(5, -1, 7, 1)}, Aabb2{{-1, -1}, {20, 20}});
  expect_clean(config<2>(w, {{0, 0}, {2, 0}, {6, 8}, {4, 0}}));
}

TEST(Certificate2, CommRangeExactlyR) {
  const World2 w = world2();
  expect_clean(config<2>(w, {{0, 0}, {6, 8}}));
  expect_violation(config<2>(w, {{0, 0}, {6, up(8)}}), VK::CommDisconnected, {0, 1}, 0);
}

TEST(Certificate2, CollisionExactly2r) {
  const World2 w = world2();
  expect_clean(config<2>(w, {{0, 0}, {2, 0}}));
  expect_violation(config<2>(w, {{0, 0}, {down(2), 0}}), VK::Collision, {0, 1});
  expect_violation(config<2>(w, {{3, 3}, {3, 3}}), VK::Collision, {0, 1});  // coincident
}

TEST(Certificate2, ObstacleClearanceExactlyR) {
  const World2 w = world2({box(5, -1, 7, 1)});
  expect_clean(config<2>(w, {{4, 0}}));
  expect_violation(config<2>(w, {{up(4), 0}}), VK::ObstacleClearance, {0});
  expect_violation(config<2>(w, {{6, 0}}), VK::ObstacleClearance, {0});  // centre inside
}

TEST(Certificate2, ObstacleClearanceAtACorner) {
  // Corner (10, 0); (7, 4) is exactly 5 away (3-4-5) and the nearest obstacle point.
  const World2 w = world2({box(10, -4, 14, 0)});
  const CertDef def{10.0, 5.0};
  expect_clean(config<2>(w, {{7, 4}}, {}, def));
  expect_violation(config<2>(w, {{7, down(4)}}, {}, def), VK::ObstacleClearance, {0});
}

TEST(Certificate2, OutOfBoundsExactlyR) {
  const World2 w = world2({}, Aabb2{{-1, -1}, {20, 20}});
  expect_clean(config<2>(w, {{0, 0}, {0, 8}, {8, 8}, {8, 0}}));
  expect_clean(config<2>(w, {{19, 19}}));
  expect_violation(config<2>(w, {{down(0), 0}}), VK::OutOfBounds, {0});
  expect_violation(config<2>(w, {{5, 5}, {19, up(19)}}), VK::OutOfBounds, {1});
}

TEST(Certificate2, SensingBlockedByWall) {
  const World2 w = world2({box(3.5, -5, 4.5, 5)});
  expect_violation(config<2>(w, {{0, 0}, {8, 0}}), VK::SensingDisconnected, {0, 1});
  expect_clean(config<2>(w, {{0, 6}, {8, 6}}));  // line above the wall, 1 away from it
}

TEST(Certificate2, SightTouchingAFailedBodyIsBlocked) {
  const World2 w = world2();
  const std::vector<std::uint8_t> failed_mid{1, 0, 1};
  // Robot 1's body touches the segment 0-2 exactly (distance r): blocked.
  expect_violation(config<2>(w, {{0, 0}, {4, 1}, {8, 0}}, {failed_mid, {}}),
                   VK::SensingDisconnected, {0, 2});
  expect_clean(config<2>(w, {{0, 0}, {4, 1.5}, {8, 0}}, {failed_mid, {}}));
  // All active: 0-1-2 sense each other around the body.
  expect_clean(config<2>(w, {{0, 0}, {4, 1}, {8, 0}}));
}

TEST(Certificate2, FailedRobotIsNoRelayButOccupiesSpace) {
  const World2 w = world2();
  const std::vector<Vec2> line{{0, 0}, {9, 0}, {18, 0}};
  const std::vector<std::uint8_t> failed_mid{1, 0, 1};
  expect_clean(config<2>(w, line));
  expect_violation(config<2>(w, line, {failed_mid, {}}), VK::CommDisconnected, {0, 2});
  // A failed robot still collides.
  expect_violation(config<2>(w, {{0, 0}, {1, 0}}, {std::vector<std::uint8_t>{1, 0}, {}}),
                   VK::Collision, {0, 1});
}

TEST(Certificate2, DeclaredPartitionChecksEachGroup) {
  const World2 w = world2();
  const std::vector<Vec2> line{{0, 0}, {9, 0}, {18, 0}};
  const std::vector<std::uint8_t> failed_mid{1, 0, 1};
  const std::vector<int> split{0, 0, 1};
  const std::vector<int> one{0, 0, 0};
  expect_clean(config<2>(w, line, {failed_mid, split}));
  const auto res = config<2>(w, line, {failed_mid, one});
  expect_violation(res, VK::CommDisconnected, {0, 2});
  EXPECT_NE(res.violation.detail.find("group 0"), std::string::npos) << res.violation.detail;
  // Groups use their induced subgraph: 0 and 2 connect only through robot 1 of another group.
  const std::vector<int> induced{0, 1, 0};
  expect_violation(config<2>(w, line, {{}, induced}), VK::CommDisconnected, {0, 2});
}

TEST(Certificate2, CheckOrderIsFixed) {
  const World2 w = world2({box(5, -1, 7, 1)});
  // Collision (0,1) and a disconnected robot 2: Collision first.
  expect_violation(config<2>(w, {{0, 0}, {1, 0}, {50, 0}}), VK::Collision, {0, 1});
  // Robot 0 in the obstacle, robot 1 out of bounds: OutOfBounds first.
  expect_violation(config<2>(w, {{6, 0}, {99.5, 0}}), VK::OutOfBounds, {1});
  // Smallest colliding pair by (i, j): (1, 4) before (2, 3).
  expect_violation(config<2>(w, {{-20, 0}, {-10, 0}, {-15, 9}, {-15, 10}, {-10, 1}}), VK::Collision,
                   {1, 4});
}

TEST(Certificate2, LatticeAtExactly2rIsCleanAndOneShiftIsCaught) {
  const World2 w = world2();
  std::vector<Vec2> pos;
  for (int i = 0; i < 20; ++i)
    for (int j = 0; j < 20; ++j) pos.push_back(Vec2(2.0 * i - 20, 2.0 * j - 20));
  expect_clean(config<2>(w, pos));
  pos[7 * 20 + 9][0] = up(pos[7 * 20 + 9][0]);  // closer to (8, 9)
  expect_violation(config<2>(w, pos), VK::Collision, {7 * 20 + 9, 8 * 20 + 9});
}

// ---- the sequential push, 2D ----------------------------------------------------------------

TEST(Certificate2, SweptObstacleExactlyR) {
  const Move<2> m{0, {0, 0}, {10, 0}};
  expect_clean(stepc<2>(world2({box(4, 1, 6, 3)}), {{0, 0}}, {m}, {{10, 0}}));
  expect_violation(stepc<2>(world2({box(4, down(1), 6, 3)}), {{0, 0}}, {m}, {{10, 0}}, 5),
                   VK::SweptObstacle, {0}, 5);
  // Straight through a thin wall: both ends clear.
  const World2 wall = world2({box(4.5, -50, 5.5, 50)});
  expect_clean(config<2>(wall, {{0, 0}}));
  expect_clean(config<2>(wall, {{10, 0}}));
  expect_violation(stepc<2>(wall, {{0, 0}}, {m}, {{10, 0}}), VK::SweptObstacle, {0});
}

TEST(Certificate2, MidMoveCollisionWithCleanEnds) {
  const World2 w = world2();
  const Move<2> m{0, {0, 0}, {8, 0}};
  const std::vector<Vec2> before{{0, 0}, {4, 1}}, after{{8, 0}, {4, 1}};
  expect_clean(config<2>(w, before));
  expect_clean(config<2>(w, after));
  expect_violation(stepc<2>(w, before, {m}, after), VK::SweptCollision, {0, 1});
  // Passing exactly 2r from the body is clean.
  expect_clean(stepc<2>(w, {{0, 0}, {4, 2}}, {m}, {{8, 0}, {4, 2}}));
  expect_violation(stepc<2>(w, {{0, 0}, {4, down(2)}}, {m}, {{8, 0}, {4, down(2)}}),
                   VK::SweptCollision, {0, 1});
}

TEST(Certificate2, PushOrderMatters) {
  const World2 w = world2();
  const std::vector<Vec2> before{{0, 0}, {4, 0}, {8, 0}}, after{{4, 0}, {8, 0}, {12, 0}};
  const Move<2> a{0, {0, 0}, {4, 0}}, b{1, {4, 0}, {8, 0}}, c{2, {8, 0}, {12, 0}};
  expect_clean(stepc<2>(w, before, {c, b, a}, after));  // head first
  expect_violation(stepc<2>(w, before, {a, b, c}, after), VK::SweptCollision, {0, 1});
}

TEST(Certificate2, MovedRobotsStandAtTheirArrival) {
  const World2 w = world2();
  const std::vector<Vec2> before{{0, 0}, {6, 0}}, after{{5, 3}, {6, 6}};
  const Move<2> m0{0, {0, 0}, {5, 3}}, m1{1, {6, 0}, {6, 6}};
  // Robot 1's segment x = 6 passes 1 from robot 0's arrival (5, 3), 6 from its start.
  expect_violation(stepc<2>(w, before, {m0, m1}, after), VK::SweptCollision, {0, 1});
  expect_clean(stepc<2>(w, before, {m1, m0}, after));
}

TEST(Certificate2, MovesMustLeadFromBeforeToAfter) {
  const World2 w = world2();
  const std::vector<Vec2> before{{0, 0}, {4, 0}};
  expect_violation(stepc<2>(w, before, {}, {{0, 0}, {4, 1}}), VK::MoveMismatch, {1});
  expect_violation(stepc<2>(w, before, {{1, {4, 1}, {4, 2}}}, {{0, 0}, {4, 2}}), VK::MoveMismatch,
                   {1});
  expect_violation(stepc<2>(w, before, {{2, {4, 0}, {4, 2}}}, {{0, 0}, {4, 2}}), VK::MoveMismatch,
                   {});
  expect_violation(stepc<2>(w, before, {{1, {4, 0}, {4, 2}}}, {{0, 0}, {4, 3}}), VK::MoveMismatch,
                   {1});
  // A robot moves at most once per step, even along a chain of segments that fits.
  const auto twice = stepc<2>(w, before, {{1, {4, 0}, {4, 2}}, {1, {4, 2}, {5, 2}}}, {{0, 0}, {5, 2}});
  expect_violation(twice, VK::MoveMismatch, {1});
  EXPECT_NE(twice.violation.detail.find("second time"), std::string::npos) << twice.violation.detail;
}

TEST(Certificate2, MoveStartOutOfBounds) {
  // `before` is not re-checked (it was the previous step's `after`), the move's start is.
  const World2 w = world2({}, Aabb2{{-10, -10}, {10, 10}});
  expect_violation(stepc<2>(w, {{0, 9.5}}, {{0, {0, 9.5}, {0, 0}}}, {{0, 0}}, 7), VK::OutOfBounds,
                   {0}, 7);
}

TEST(Certificate2, StaticChecksOfAfterComeBeforeTheMoves) {
  const World2 w = world2();
  // After: robot 1 collides with robot 0 and its move also sweeps through robot 0.
  const Move<2> m{1, {-4, 0}, {1, 0}};
  expect_violation(stepc<2>(w, {{0, 0}, {-4, 0}}, {m}, {{0, 0}, {1, 0}}), VK::Collision, {0, 1});
}

TEST(Certificate2, LongMoveThroughACrowdUsesTheRightCandidates) {
  // 30 x 20 lattice, spacing 3 (enough robots that the grid, not the all-robots scan, proposes
  // the candidates); robot 0 travels along y = -5, 2 below the lattice's lowest row y = -3:
  // exactly 2r from every robot of that row -> clean; a hair closer -> the first robot in id
  // order it passes is reported.
  const World2 w = world2();
  std::vector<Vec2> before{{-45, -5}};
  for (int i = 0; i < 30; ++i)
    for (int j = 0; j < 20; ++j) before.push_back(Vec2(3.0 * i - 44, 3.0 * j - 3));
  std::vector<Vec2> after = before;
  after[0] = Vec2(50, -5);
  expect_clean(stepc<2>(w, before, {{0, before[0], after[0]}}, after));
  std::vector<Vec2> b2 = before, a2 = after;
  b2[0][1] = a2[0][1] = up(-5);
  expect_violation(stepc<2>(w, b2, {{0, b2[0], a2[0]}}, a2), VK::SweptCollision, {0, 1});
}

// ---- 3D -------------------------------------------------------------------------------------

TEST(Certificate3, ExactBoundaries) {
  const World3 w = world3();
  expect_clean(config<3>(w, {{0, 0, 0}, {2, 0, 0}}));
  expect_violation(config<3>(w, {{0, 0, 0}, {down(2), 0, 0}}), VK::Collision, {0, 1});
  const CertDef def7{7.0, 1.0};
  expect_clean(config<3>(w, {{0, 0, 0}, {2, 3, 6}}, {}, def7));  // distance exactly 7
  expect_violation(config<3>(w, {{0, 0, 0}, {2, 3, up(6)}}, {}, def7), VK::CommDisconnected,
                   {0, 1});
  expect_clean(config<3>(w, {{-99, -99, -99}}));
  expect_violation(config<3>(w, {{-99, -99, down(-99)}}), VK::OutOfBounds, {0});
}

TEST(Certificate3, ObstacleClearance) {
  const World3 w = world3({roof()});
  expect_clean(config<3>(w, {{0, 0, 1}}));
  expect_violation(config<3>(w, {{0, 0, up(1)}}), VK::ObstacleClearance, {0});
  // Deep inside a closed box (far from every face) is still an obstacle.
  const World3 solid = world3(cube({-10, -10, -10}, {10, 10, 10}));
  expect_violation(config<3>(solid, {{0, 0, 0}}), VK::ObstacleClearance, {0});
  expect_clean(config<3>(solid, {{0, 0, 11}}));
}

TEST(Certificate3, Sensing) {
  const World3 w = world3({roof()});
  expect_violation(config<3>(w, {{0, 0, 0}, {0, 0, 4}}), VK::SensingDisconnected, {0, 1});
  const World3 free = world3();
  const std::vector<std::uint8_t> failed_mid{1, 0, 1};
  expect_violation(config<3>(free, {{0, 0, 0}, {0, 1, 4}, {0, 0, 8}}, {failed_mid, {}}),
                   VK::SensingDisconnected, {0, 2});
  expect_clean(config<3>(free, {{0, 0, 0}, {0, 1.5, 4}, {0, 0, 8}}, {failed_mid, {}}));
}

TEST(Certificate3, Push) {
  const World3 w = world3({roof()});
  // Through the roof: both ends clean, the capsule is not.
  expect_clean(config<3>(w, {{0, 0, 4}}));
  expect_violation(stepc<3>(w, {{0, 0, 0}}, {{0, {0, 0, 0}, {0, 0, 4}}}, {{0, 0, 4}}),
                   VK::SweptObstacle, {0});
  // Parallel to the roof at exactly r.
  expect_clean(stepc<3>(w, {{-2, 0, 1}}, {{0, {-2, 0, 1}, {2, 0, 1}}}, {{2, 0, 1}}));
  const World3 free = world3();
  const Move<3> m{0, {0, 0, 0}, {8, 0, 0}};
  expect_violation(stepc<3>(free, {{0, 0, 0}, {4, 1, 1}}, {m}, {{8, 0, 0}, {4, 1, 1}}),
                   VK::SweptCollision, {0, 1});
  expect_clean(stepc<3>(free, {{0, 0, 0}, {4, 0, 2}}, {m}, {{8, 0, 0}, {4, 0, 2}}));
  const std::vector<Vec3> before{{0, 0, 0}, {0, 0, 4}, {0, 0, 8}};
  const std::vector<Vec3> after{{0, 0, 4}, {0, 0, 8}, {0, 0, 12}};
  const Move<3> a{0, before[0], after[0]}, b{1, before[1], after[1]}, c{2, before[2], after[2]};
  expect_clean(stepc<3>(free, before, {c, b, a}, after));
  expect_violation(stepc<3>(free, before, {b, c, a}, after), VK::SweptCollision, {1, 2});
}

// ---- helpers and seeded properties ----------------------------------------------------------

TEST(Certificate, CommunicationComponents) {
  const std::vector<Vec2> pos{{0, 0}, {20, 0}, {5, 0}, {25, 0}, {50, 0}};
  EXPECT_EQ(communication_components<2>(pos, 10.0), (std::vector<int>{0, 1, 0, 1, 2}));
  const std::vector<std::uint8_t> active{1, 1, 0, 1, 1};
  EXPECT_EQ(communication_components<2>(pos, 10.0, active), (std::vector<int>{0, 1, -1, 1, 2}));
  const std::vector<Vec3> p3{{0, 0, 0}, {6, 0, 8}, {6, 0, up(8)}};
  EXPECT_EQ(communication_components<3>(p3, 10.0), (std::vector<int>{0, 0, 0}));
}

TEST(Certificate, RandomCollisionsMatchBruteForce) {
  const World2 w = world2();
  for (std::uint64_t seed = 1; seed <= 30; ++seed) {
    Rng rng(seed);
    const int n = 20 + 10 * static_cast<int>(seed);
    std::vector<Vec2> pos;
    for (int i = 0; i < n; ++i) pos.push_back(Vec2(rng.uniform(0, 60), rng.uniform(0, 60)));
    int bi = -1, bj = -1;
    for (int i = 0; i < n && bi < 0; ++i)
      for (int j = i + 1; j < n && bi < 0; ++j)
        if (compare_distance<2>(pos[i], pos[j], 2.0) == Sign::Negative) bi = i, bj = j;
    const auto res = config<2>(w, pos);
    if (bi >= 0) {
      expect_violation(res, VK::Collision, {bi, bj});
    } else {
      EXPECT_TRUE(res.ok() || res.violation.kind != VK::Collision) << "seed " << seed;
    }
  }
}

// ---- the timed schedule, 2D (issue 16) --------------------------------------------------------

Move<2> timed_move(int robot, Vec2 from, Vec2 to, double t0, double t1) {
  Move<2> m{robot, from, to};
  m.t_start = t0;
  m.t_end = t1;
  return m;
}

TEST(CertificateTimed, CrossingRobotsAreCaught) {
  // Robots 0 and 1 swap sides along perpendicular lines that cross at the origin at t = 5.
  const World2 w = world2();
  const std::vector<Vec2> before{{-5, 0}, {0, -5}}, after{{5, 0}, {0, 5}};
  const auto res = certify_step<2>(w, kDef, 3, before,
                                   std::vector<Move<2>>{timed_move(0, {-5, 0}, {5, 0}, 0, 10),
                                                        timed_move(1, {0, -5}, {0, 5}, 0, 10)},
                                   after);
  expect_violation(res, VK::SweptCollision, {0, 1}, 3);
  EXPECT_NE(res.violation.detail.find("at t = 5 s"), std::string::npos) << res.violation.detail;
  // One after the other, they never meet: robot 0 has left the crossing when robot 1 arrives.
  expect_clean(certify_step<2>(w, kDef, 3, before,
                               std::vector<Move<2>>{timed_move(0, {-5, 0}, {5, 0}, 0, 10),
                                                    timed_move(1, {0, -5}, {0, 5}, 10, 20)},
                               after));
}

TEST(CertificateTimed, PassingAtExactly2rIsClean) {
  // Opposite lanes 2 apart (2r = 2): closest at t = 4, exactly 2r.
  const World2 w = world2();
  const auto pass = [&](double lane) {
    const std::vector<Vec2> before{{-4, 0}, {4, lane}}, after{{4, 0}, {-4, lane}};
    return certify_step<2>(w, kDef, 1, before,
                           std::vector<Move<2>>{timed_move(0, before[0], after[0], 0, 8),
                                                timed_move(1, before[1], after[1], 0, 8)},
                           after);
  };
  expect_clean(pass(2));
  expect_violation(pass(down(2)), VK::SweptCollision, {0, 1});
}

// The closest approach of two motions on [0, 1] in plain doubles, the formula a naive checker
// would use: relative position p + t v, t* = -p.v / v.v clamped, distance^2 < c^2.
bool naive_closer(const TimedMove<2>& a, const TimedMove<2>& b, double c) {
  const Vec2 p = b.from - a.from;
  const Vec2 v = (b.to - b.from) - (a.to - a.from);
  const double t = std::clamp(-p.dot(v) / v.dot(v), 0.0, 1.0);
  return (p + t * v).squaredNorm() < c * c;
}

TEST(CertificateTimed, OneUlpInside2rIsCaughtWhereDoublesMissIt) {
  // Robot 1 passes robot 0 side by side at an angle; its lane offset s is stepped down with
  // nextafter to the first value whose exact closest approach is below 2r. The certificate
  // catches every such case; the naive double formula misses some of them.
  const World2 w = world2();
  int naive_misses = 0;
  for (std::uint64_t seed = 1; seed <= 200; ++seed) {
    Rng rng(seed);
    const double th = rng.uniform(0.0, 3.14159);
    const Vec2 u(std::cos(th), std::sin(th)), n(-std::sin(th), std::cos(th));
    const Vec2 a0 = -3.0 * u, a1 = 3.0 * u;
    const auto motions = [&](double s) {
      return std::array<TimedMove<2>, 2>{TimedMove<2>{a0, a1, 0, 1},
                                         TimedMove<2>{s * n + 4.0 * u, s * n - 4.0 * u, 0, 1}};
    };
    double s = 2.0 + 1e-12;
    while (compare_motion_separation<2>(motions(s)[0], motions(s)[1], 2.0, 0, 1) != Sign::Negative)
      s = down(s);
    const auto m = motions(s);
    const std::vector<Vec2> before{m[0].from, m[1].from}, after{m[0].to, m[1].to};
    const auto res = certify_step<2>(
        w, CertDef{10.0, 1.0, 100.0}, 1, before,
        std::vector<Move<2>>{timed_move(0, m[0].from, m[0].to, 0, 1),
                             timed_move(1, m[1].from, m[1].to, 0, 1)},
        after);
    if (res.ok() || res.violation.kind != VK::Collision)  // ends may already collide: skip
      expect_violation(res, VK::SweptCollision, {0, 1});
    naive_misses += !naive_closer(m[0], m[1], 2.0);
  }
  EXPECT_GT(naive_misses, 0);
}

TEST(CertificateTimed, ChainUTurnNeedsTheDelayedStart) {
  // A push around a U: tail 0 at (0,0), 1 at (0,2.5), head 2 at (2.5,2.5) goes to (2.5,0).
  // Started together, 0 and 1 come within 1.77 < 2r; the schedule rule delays the starts.
  const World2 w = world2();
  const std::vector<Vec2> before{{0, 0}, {0, 2.5}, {2.5, 2.5}}, after{{0, 2.5}, {2.5, 2.5}, {2.5, 0}};
  std::vector<Move<2>> moves{{2, before[2], after[2]}, {1, before[1], after[1]}, {0, before[0], after[0]}};
  std::vector<Move<2>> together = moves;
  for (Move<2>& m : together) m.t_end = move_duration<2>(m.from, m.to, 1.0);
  expect_violation(certify_step<2>(w, kDef, 1, before, together, after), VK::SweptCollision, {2, 1});
  const Schedule sc = schedule_moves<2>(before, moves, 1.0, 1.0);
  ASSERT_EQ(sc.status, ScheduleStatus::Clear);
  for (std::size_t k = 0; k < moves.size(); ++k) {
    moves[k].t_start = sc.times[k].t_start;
    moves[k].t_end = sc.times[k].t_end;
  }
  EXPECT_GT(moves[1].t_start, 0.0);
  expect_clean(certify_step<2>(w, kDef, 1, before, moves, after));
}

TEST(CertificateTimed, LaterPushEntersASpotStillBeingLeft) {
  // Push 0 moves robot 0 from (0,0) to (5,0); push 1 moves robot 1 from (-2.5,0) into (0,0).
  // If robot 0 leaves slowly (over 10 s) while robot 1 arrives in 2.5 s, they meet: caught. The
  // schedule lets robot 1 follow at full speed, 2.5 behind: clean.
  const World2 w = world2();
  const std::vector<Vec2> before{{0, 0}, {-2.5, 0}}, after{{5, 0}, {0, 0}};
  std::vector<Move<2>> slow{timed_move(0, before[0], after[0], 0, 10),
                            timed_move(1, before[1], after[1], 0, 2.5)};
  slow[1].push = 1;
  const auto res = certify_step<2>(w, kDef, 4, before, slow, after);
  expect_violation(res, VK::SweptCollision, {0, 1}, 4);
  std::vector<Move<2>> moves{{0, before[0], after[0]}, {1, before[1], after[1], 1}};
  const Schedule sc = schedule_moves<2>(before, moves, 1.0, 1.0);
  ASSERT_EQ(sc.status, ScheduleStatus::Clear);
  EXPECT_EQ(sc.times[1].t_start, 0.0);
  for (std::size_t k = 0; k < moves.size(); ++k) {
    moves[k].t_start = sc.times[k].t_start;
    moves[k].t_end = sc.times[k].t_end;
  }
  expect_clean(certify_step<2>(w, kDef, 4, before, moves, after));
}

TEST(CertificateTimed, SpeedAndTimesAreChecked) {
  const World2 w = world2();
  const std::vector<Vec2> before{{0, 0}}, after{{3, 4}};
  const double t = move_duration<2>(before[0], after[0], 1.0);  // 5, the exact bound
  expect_clean(certify_step<2>(w, kDef, 1, before,
                               std::vector<Move<2>>{timed_move(0, before[0], after[0], 2, 2 + t)},
                               after));
  expect_violation(certify_step<2>(w, kDef, 1, before,
                                   std::vector<Move<2>>{timed_move(0, before[0], after[0], 0, down(5))},
                                   after),
                   VK::SpeedExceeded, {0});
  for (const auto& [t0, t1] : std::vector<std::pair<double, double>>{
           {-1, 5}, {6, 5}, {0, std::numeric_limits<double>::infinity()}, {std::nan(""), 5}})
    expect_violation(certify_step<2>(w, kDef, 1, before,
                                     std::vector<Move<2>>{timed_move(0, before[0], after[0], t0, t1)},
                                     after),
                     VK::BadTiming, {0});
  EXPECT_STREQ(to_string(VK::SpeedExceeded), "SpeedExceeded");
  EXPECT_STREQ(to_string(VK::BadTiming), "BadTiming");
}

TEST(Certificate, RandomSweptMovesMatchBruteForce) {
  const World2 w = world2();
  std::vector<Vec2> lattice;
  for (int i = 0; i < 12; ++i)
    for (int j = 0; j < 12; ++j) lattice.push_back(Vec2(5.0 * i, 5.0 * j));
  const int n = static_cast<int>(lattice.size());
  Certifier<2> cert(w, kDef);
  int checked = 0, swept = 0;
  for (std::uint64_t seed = 1; seed <= 200; ++seed) {
    Rng rng(seed);
    const int k = static_cast<int>(rng.below(static_cast<std::uint64_t>(n)));
    // Short and long moves: the grid proposes candidates for short ones, long ones scan all.
    const double reach = seed % 2 ? 8.0 : 40.0;
    const Vec2 to = (lattice[k] + Vec2(rng.uniform(-reach, reach), rng.uniform(-reach, reach)))
                        .cwiseMax(0.0)
                        .cwiseMin(55.0);
    std::vector<Vec2> after = lattice;
    after[k] = to;
    if (!cert.configuration(0, after).ok()) continue;
    int hit = -1;
    for (int j = 0; j < n && hit < 0; ++j)
      if (j != k &&
          compare_point_segment_distance<2>(lattice[j], lattice[k], to, 2.0) == Sign::Negative)
        hit = j;
    const auto moves = sequential<2>({{k, lattice[k], to}});
    const auto res = cert.step(1, lattice, moves, after);
    ++checked;
    if (hit >= 0) {
      ++swept;
      expect_violation(res, VK::SweptCollision, {k, hit});
    } else {
      expect_clean(res);
    }
  }
  EXPECT_GT(checked, 50);
  EXPECT_GT(swept, 10);
  EXPECT_GT(checked - swept, 10);
}

TEST(Certificate, ResultIndependentOfThreadCount) {
  const World2 w = world2({box(20, 20, 24, 24)});
  Rng rng(99);
  std::vector<Vec2> pos;
  for (int i = 0; i < 2000; ++i) pos.push_back(Vec2(rng.uniform(-90, 90), rng.uniform(-90, 90)));
  const int threads = omp_get_max_threads();
  omp_set_num_threads(1);
  const auto one = config<2>(w, pos);
  omp_set_num_threads(4);
  const auto four = config<2>(w, pos);
  omp_set_num_threads(threads);
  ASSERT_FALSE(one.ok());
  EXPECT_EQ(one.violation.kind, four.violation.kind);
  EXPECT_EQ(one.violation.robots, four.violation.robots);
  EXPECT_EQ(one.violation.detail, four.violation.detail);
}

TEST(Certificate, CertifierReuseMatchesOneShot) {
  const World2 w = world2({box(3.5, -5, 4.5, 5)});
  Certifier<2> c(w, kDef);
  const std::vector<Vec2> blocked{{0, 0}, {8, 0}}, open{{0, 6}, {8, 6}};
  expect_violation(c.configuration(3, blocked), VK::SensingDisconnected, {0, 1}, 3);
  expect_clean(c.configuration(4, open));
  expect_violation(c.configuration(5, blocked), VK::SensingDisconnected, {0, 1}, 5);
  EXPECT_STREQ(to_string(VK::SweptCollision), "SweptCollision");
}

}  // namespace
}  // namespace ripsnav
