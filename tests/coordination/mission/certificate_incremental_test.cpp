// The incremental certificate (kept clearance verdicts, collision pairs, communication edges,
// sight verdicts and connectivity) of a long-lived Certifier: over seeded random sequences in 2D
// and 3D (a jittered lattice whose robots move a few at a time, onto sight lines and away from
// them; a failure event; a declared partition in the last quarter), every check equals a fresh
// from-scratch certificate (verdict, kind, robots, detail). Each sequence injects every kind of
// violation the static check reports, cuts a satellite's only sight line for three steps,
// holds sight flips that only a mover's old centre explains (and flips only its new centre
// explains), and shifts chains of robots by one place as a push does. Certifiers that skip the re-check of a lost edge or sight line, keep a stale
// collision pair or clearance verdict, or skip either centre fail these tests.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <string>
#include <vector>

#include "coordination/mission/certificate.hpp"
#include "geometry/predicates.hpp"
#include "geometry/rng.hpp"
#include "geometry/sensing.hpp"
#include "tests/geometry/box_triangles.hpp"

namespace ripsnav {
namespace {

using VK = ViolationKind;

constexpr double kR = 10.0, kr = 1.0, kSpacing = 5.0;
constexpr int kSide2 = 8, kSide3 = 4;  // lattice sites per axis

// A thin wall just beyond the lattice's last x column: sight through it is blocked, range is not.
World2 make_world(Vec2 /*tag*/) {
  const double x0 = (kSide2 - 1) * kSpacing + 5;
  const double y1 = (kSide2 - 1) * kSpacing + 2;
  Polygon wall{{{x0, -2}, {x0 + 0.5, -2}, {x0 + 0.5, y1}, {x0, y1}}, {}};
  return World2::create(Aabb2{{-15, -15}, {x0 + 25, y1 + 13}}, {wall}, "incremental");
}

World3 make_world(Vec3 /*tag*/) {
  const double x0 = (kSide3 - 1) * kSpacing + 5;
  const double y1 = (kSide3 - 1) * kSpacing + 2;
  std::vector<Triangle3> t = test::box_triangles(Vec3(x0, -2, -2), Vec3(x0 + 0.5, y1, y1));
  return World3::create(Aabb3{{-15, -15, -15}, {x0 + 25, y1 + 13, y1 + 13}}, std::move(t),
                        "incremental");
}

void expect_same(const CertificateResult& got, const CertificateResult& want, int step,
                 const char* who) {
  ASSERT_EQ(got.status, want.status) << who << " at step " << step << ": " << want.violation.detail
                                     << " / " << got.violation.detail;
  if (want.ok()) return;
  EXPECT_EQ(to_string(got.violation.kind), std::string(to_string(want.violation.kind)))
      << who << " at step " << step;
  EXPECT_EQ(got.violation.robots, want.violation.robots) << who << " at step " << step;
  EXPECT_EQ(got.violation.step, want.violation.step) << who;
  EXPECT_EQ(got.violation.detail, want.violation.detail) << who << " at step " << step;
}

template <int D>
double mid_x() {
  return (D == 2 ? kSide2 - 1 : kSide3 - 1) * kSpacing / 2;
}

template <int D>
struct Sequence {
  WorldOf<D> world = make_world(Vec<D>(Vec<D>::Zero()));
  std::vector<Vec<D>> home, pos;
  std::vector<std::uint8_t> active;
  int a = -1, b = -1, f = -1;  // satellite A seen only from lattice robot B; failed robot F
  Vec<D> park;                 // where F stands when it blocks nothing

  // Counts over the sequence (that the comparison is not vacuous).
  int kinds[5] = {0, 0, 0, 0, 0};  // OutOfBounds, ObstacleClearance, Collision, Comm, Sensing
  int clean = 0, old_only_flips = 0, new_only_flips = 0, shifts = 0;

  explicit Sequence(Rng& rng) {
    const int side = D == 2 ? kSide2 : kSide3;
    int sites = 1;
    for (int d = 0; d < D; ++d) sites *= side;
    for (int s = 0; s < sites; ++s) {
      Vec<D> p;
      for (int d = 0, q = s; d < D; ++d, q /= side) p[d] = (q % side) * kSpacing;
      if (s > 0)  // site 0 stays exact: the satellite is placed against it
        for (int d = 0; d < D; ++d) p[d] += rng.uniform(-0.4, 0.4);
      home.push_back(p);
    }
    b = 0;
    a = static_cast<int>(home.size());
    home.push_back(home[0] - Vec<D>::Constant(0.95 * kR / std::sqrt(double(D))));
    f = static_cast<int>(home.size());
    park = world.bounds().max - Vec<D>::Constant(3);
    home.push_back(park);
    pos = home;
    active.assign(home.size(), 1);
    active[static_cast<std::size_t>(f)] = 0;
  }

  int n() const { return static_cast<int>(pos.size()); }
  bool clear_of_others(const Vec<D>& q, int self) const {
    for (int k = 0; k < n(); ++k)
      if (k != self && (pos[static_cast<std::size_t>(k)] - q).norm() < 2 * kr + 0.05) return false;
    return true;
  }
  bool walker(int k) const { return k != a && k != b && k != f; }
  int half(int k) const { return home[static_cast<std::size_t>(k)][0] < mid_x<D>() ? 0 : 1; }

  // A random lattice robot steps near its home, or onto the sight line of a random pair of
  // lattice neighbours (within r of it), if that keeps it 2r clear of every body.
  // With `halves`, only onto sight lines within the walker's own half (see the partition below).
  void random_move(Rng& rng, std::vector<int>& movers, bool halves) {
    const int lattice = a;
    int k = 0;
    do k = static_cast<int>(rng.below(static_cast<std::uint64_t>(lattice)));
    while (!walker(k) || std::count(movers.begin(), movers.end(), k));
    for (int attempt = 0; attempt < 30; ++attempt) {
      Vec<D> q = home[static_cast<std::size_t>(k)];
      if (rng.uniform() < 0.5) {
        const auto i = rng.below(static_cast<std::uint64_t>(lattice));
        const auto j = rng.below(static_cast<std::uint64_t>(lattice));
        if (i == j || static_cast<int>(i) == k || static_cast<int>(j) == k) continue;
        if ((pos[i] - pos[j]).norm() > kR) continue;
        if (halves && (half(static_cast<int>(i)) != half(k) || half(static_cast<int>(j)) != half(k)))
          continue;
        q = pos[i] + rng.uniform(0.2, 0.8) * (pos[j] - pos[i]);
        for (int d = 0; d < D; ++d) q[d] += rng.uniform(-0.55, 0.55) * kr;
      } else {
        for (int d = 0; d < D; ++d) q[d] += rng.uniform(-0.4, 0.4);
      }
      // Keep the satellite's only neighbour B (and its sight line) to itself.
      if (!clear_of_others(q, k) || (q - pos[static_cast<std::size_t>(a)]).norm() < kR + 1)
        continue;
      pos[static_cast<std::size_t>(k)] = q;
      movers.push_back(k);
      return;
    }
  }

  // A push: a chain of lattice robots, each within R of the next, moves one place along (each
  // onto the exact place the next one left) and the last steps to a new place near its home.
  // Edges between places that did not change keep their sight under other robots' ids.
  void shift_chain(Rng& rng, std::vector<int>& movers) {
    const auto unmoved_walker = [&](int k) { return walker(k) && !std::count(movers.begin(), movers.end(), k); };
    std::vector<int> chain;
    for (int tries = 0; chain.empty() && tries < 50; ++tries) {
      const int k = static_cast<int>(rng.below(static_cast<std::uint64_t>(a)));
      if (unmoved_walker(k)) chain.push_back(k);
    }
    for (int tries = 0; !chain.empty() && chain.size() < 5 && tries < 200; ++tries) {
      const int k = static_cast<int>(rng.below(static_cast<std::uint64_t>(a)));
      if (unmoved_walker(k) && !std::count(chain.begin(), chain.end(), k) &&
          (pos[static_cast<std::size_t>(k)] - pos[static_cast<std::size_t>(chain.back())]).norm() <= kR)
        chain.push_back(k);
    }
    if (chain.size() < 2) return;
    std::vector<Vec<D>> was;
    for (const int k : chain) was.push_back(pos[static_cast<std::size_t>(k)]);
    for (std::size_t i = 0; i + 1 < chain.size(); ++i) pos[static_cast<std::size_t>(chain[i])] = was[i + 1];
    const int last = chain.back();
    for (int attempt = 0; attempt < 30; ++attempt) {
      Vec<D> q = home[static_cast<std::size_t>(last)];
      for (int d = 0; d < D; ++d) q[d] += rng.uniform(-0.45, 0.45) * kSpacing;
      if (!clear_of_others(q, last) || (q - pos[static_cast<std::size_t>(a)]).norm() < kR + 1) continue;
      pos[static_cast<std::size_t>(last)] = q;
      movers.insert(movers.end(), chain.begin(), chain.end());
      ++shifts;
      return;
    }
    for (std::size_t i = 0; i < chain.size(); ++i) pos[static_cast<std::size_t>(chain[i])] = was[i];
  }

  std::vector<std::array<int, 2>> comm() const {
    std::vector<std::array<int, 2>> e;
    for (int i = 0; i < n(); ++i)
      for (int j = i + 1; j < n(); ++j)
        if (active[static_cast<std::size_t>(i)] && active[static_cast<std::size_t>(j)] &&
            within<D>(pos[static_cast<std::size_t>(i)], pos[static_cast<std::size_t>(j)], kR))
          e.push_back({i, j});
    return e;
  }

  // Sight flips between two configurations of edges whose end points did not move, classified by
  // the movers' centres within r of the segment.
  void count_flips(const std::vector<Vec<D>>& before, const std::vector<int>& movers) {
    SensingScene<D> then(world, kr), now(world, kr);
    then.update_robots(before);
    now.update_robots(pos);
    auto near = [&](const std::vector<Vec<D>>& at, const Vec<D>& p, const Vec<D>& q) {
      for (const int m : movers)
        if (compare_point_segment_distance<D>(at[static_cast<std::size_t>(m)], p, q, kr) !=
            Sign::Positive)
          return true;
      return false;
    };
    for (const auto& [i, j] : comm()) {
      if (std::count(movers.begin(), movers.end(), i) ||
          std::count(movers.begin(), movers.end(), j))
        continue;
      if (then.line_of_sight(i, j) == now.line_of_sight(i, j)) continue;
      const Vec<D>& p = pos[static_cast<std::size_t>(i)];
      const Vec<D>& q = pos[static_cast<std::size_t>(j)];
      const bool by_old = near(before, p, q), by_new = near(pos, p, q);
      EXPECT_TRUE(by_old || by_new) << "a flip no mover explains";
      old_only_flips += by_old && !by_new;
      new_only_flips += by_new && !by_old;
    }
  }

  void tally(const CertificateResult& res) {
    if (res.ok()) {
      ++clean;
      return;
    }
    switch (res.violation.kind) {
      case VK::OutOfBounds:
        ++kinds[0];
        break;
      case VK::ObstacleClearance:
        ++kinds[1];
        break;
      case VK::Collision:
        ++kinds[2];
        break;
      case VK::CommDisconnected:
        ++kinds[3];
        break;
      case VK::SensingDisconnected:
        ++kinds[4];
        break;
      default:
        break;
    }
  }
};

// One injection per phase of a 20-step cycle; the robot goes back (to the same bits) next step.
template <int D>
void inject(Sequence<D>& s, int phase, int k, std::vector<int>& movers) {
  const double wall = (D == 2 ? kSide2 - 1 : kSide3 - 1) * kSpacing + 5;
  const double mid = (D == 2 ? kSide2 - 1 : kSide3 - 1) * kSpacing / 2;
  Vec<D> q = Vec<D>::Constant(mid);
  switch (phase) {
    case 5:
      q[0] = s.world.bounds().min[0] + 0.5 * kr;
      break;  // out of bounds
    case 7:
      q[0] = wall - 0.5 * kr;
      break;  // obstacle clearance
    case 9:
      q = s.pos[static_cast<std::size_t>(k == 1 ? 2 : 1)];  // collision
      q[0] += 1.2 * kr;
      break;
    case 11:
      q = s.world.bounds().min + Vec<D>::Constant(2);
      q[0] = wall + 10;
      break;  // comm
    case 13:
      q[0] = wall + 0.5 + 1.5 * kr;
      break;  // sensing, behind the wall
    default:
      return;
  }
  s.pos[static_cast<std::size_t>(k)] = q;
  movers.push_back(k);
}

template <int D>
void run_sequence(std::uint64_t seed, int steps) {
  Rng rng(seed);
  Sequence<D> s(rng);
  const CertDef def{.R = kR, .r = kr, .max_speed = 1e6};
  CertDef long_def = def;
  long_def.full_every = 1000;
  Certifier<D> by_config(s.world, def), by_step(s.world, def), long_run(s.world, long_def);
  {  // Preconditions of the satellite: its only communication neighbour is B.
    int nb = 0;
    for (int k = 0; k < s.n(); ++k)
      nb += k != s.a && s.active[static_cast<std::size_t>(k)] &&
            within<D>(s.pos[static_cast<std::size_t>(s.a)], s.pos[static_cast<std::size_t>(k)], kR);
    ASSERT_EQ(nb, 1);
  }
  int injected = -1;
  Vec<D> injected_from = Vec<D>::Zero();
  int checked_old_only_case = 0, sensing_cut = 0;
  for (int t = 1; t <= steps; ++t) {
    const std::vector<Vec<D>> before = s.pos;
    std::vector<int> movers;
    const int phase = t % 20;
    if (injected >= 0) {  // undo last step's injection
      s.pos[static_cast<std::size_t>(injected)] = injected_from;
      movers.push_back(injected);
      injected = -1;
    }
    if (phase == 15) {  // F onto A's only sight line, for three steps
      s.pos[static_cast<std::size_t>(s.f)] =
          (s.pos[static_cast<std::size_t>(s.a)] + s.pos[static_cast<std::size_t>(s.b)]) / 2;
      movers.push_back(s.f);
    } else if (phase == 18) {
      s.pos[static_cast<std::size_t>(s.f)] = s.park;
      movers.push_back(s.f);
    }
    int extra = 1 + static_cast<int>(rng.below(3));
    const bool grouped = t > 3 * steps / 4;
    if (t == 3 * steps / 4 + 1) {
      extra = 0;  // everyone home: the partition's groups start connected
      for (int k = 0; k < s.n(); ++k)
        if (s.pos[static_cast<std::size_t>(k)] != s.home[static_cast<std::size_t>(k)]) {
          s.pos[static_cast<std::size_t>(k)] = s.home[static_cast<std::size_t>(k)];
          movers.push_back(k);
        }
    }
    if (rng.below(2) == 0) s.shift_chain(rng, movers);
    for (int m = 0; m < extra; ++m) s.random_move(rng, movers, grouped);
    if (phase == 5 || phase == 7 || phase == 9 || phase == 11 || phase == 13) {
      int k = 0;
      do k = static_cast<int>(rng.below(static_cast<std::uint64_t>(s.a)));
      while (!s.walker(k) || std::count(movers.begin(), movers.end(), k));
      injected = k;
      injected_from = s.pos[static_cast<std::size_t>(k)];
      inject<D>(s, phase, k, movers);
    }
    if (t == steps / 2) {  // a failure changes the team flags: the next check starts over
      int k = 0;
      do k = static_cast<int>(rng.below(static_cast<std::uint64_t>(s.a)));
      while (!s.walker(k) || std::count(movers.begin(), movers.end(), k));
      s.active[static_cast<std::size_t>(k)] = 0;
    }
    // The last quarter declares a partition (the lattice's halves in x by home site): the groups'
    // own graphs. Walkers that left their half may disconnect their group.
    std::vector<int> groups;
    if (grouped)
      for (int k = 0; k < s.n(); ++k) groups.push_back(s.half(k));
    const TeamFlags team{s.active, groups};
    std::vector<Move<D>> moves;
    double at = 0;
    for (const int k : movers) {
      const auto u = static_cast<std::size_t>(k);
      if (before[u] == s.pos[u]) continue;
      moves.push_back({k, before[u], s.pos[u], 0, at, at + 1});
      at += 1;
    }
    std::sort(movers.begin(), movers.end());
    movers.erase(std::unique(movers.begin(), movers.end()), movers.end());
    s.count_flips(before, movers);

    const CertificateResult want = certify_configuration<D>(s.world, def, t, s.pos, team);
    expect_same(by_config.configuration(t, s.pos, team), want, t, "configuration");
    expect_same(long_run.configuration(t, s.pos, team), want, t, "full_every 1000");
    expect_same(by_step.step(t, before, moves, s.pos, team),
                certify_step<D>(s.world, def, t, before, moves, s.pos, team), t, "step");
    s.tally(want);
    if (phase >= 15 && phase <= 17 && groups.empty()) {
      ASSERT_FALSE(want.ok());
      EXPECT_EQ(want.violation.kind, VK::SensingDisconnected) << t << ": " << want.violation.detail;
    }
    // F left A's sight line: only its old centre was near it, A and B did not move. A check
    // that kept edges near an old centre unchecked would still report SensingDisconnected.
    if (phase == 18 && want.ok()) ++checked_old_only_case;
    sensing_cut += want.violation.kind == VK::SensingDisconnected && !want.ok() && !groups.empty();
  }
  EXPECT_GT(s.clean, steps / 4);
  EXPECT_GT(s.shifts, steps / 4);
  for (int k = 0; k < 5; ++k) EXPECT_GT(s.kinds[k], 0) << "static violation kind " << k;
  EXPECT_GT(s.old_only_flips, 0);
  EXPECT_GT(s.new_only_flips, 0);
  EXPECT_GT(checked_old_only_case, 0);
  EXPECT_GT(sensing_cut, 0) << "a sensing cut within a declared group";
}

TEST(CertificateIncremental, RandomSequence2D) {
  for (const std::uint64_t seed : {1u, 2u, 3u}) run_sequence<2>(seed, 240);
}

TEST(CertificateIncremental, RandomSequence3D) {
  for (const std::uint64_t seed : {11u, 12u}) run_sequence<3>(seed, 240);
}

// Bitwise-equal positions keep verdicts, and a body that comes within exactly r of a line of
// sight (touching: blocked) or leaves it is seen by the incremental check.
TEST(CertificateIncremental, TouchingBodyComesAndGoes) {
  const World2 w = World2::create(Aabb2{{-20, -20}, {20, 20}}, {}, "touch");
  const CertDef def{.R = 10, .r = 1};
  Certifier<2> c(w, def);
  std::vector<Vec2> pos{{0, 0}, {8, 0}, {4, 5}};  // 2 is a failed robot near the line 0-1
  const std::vector<std::uint8_t> active{1, 1, 0};
  const TeamFlags team{active, {}};
  for (int t = 0; t < 6; ++t) {
    pos[2] = (t % 2) ? Vec2(4, 1) : Vec2(4, 5);  // odd t: touching the segment exactly at r
    const CertificateResult res = c.configuration(t, pos, team);
    expect_same(res, certify_configuration<2>(w, def, t, pos, team), t, "touch");
    EXPECT_EQ(res.ok(), t % 2 == 0) << t;
    EXPECT_EQ(c.configuration(t, pos, team).ok(), t % 2 == 0) << "unchanged repeat " << t;
  }
}

// A robot that moves keeps its only communication edge but loses (and regains) its sight: the
// edge is a mover's edge that existed before, and its lost sight must disconnect the graph.
TEST(CertificateIncremental, MoverKeepsItsEdgeButLosesSight) {
  const World2 w = World2::create(Aabb2{{-20, -20}, {20, 20}}, {}, "mover-sight");
  const CertDef def{.R = 10, .r = 1};
  Certifier<2> c(w, def);
  // 2 is a failed robot; so are 3-7, far away (one mover of 8 robots is checked incrementally)
  std::vector<Vec2> pos{{0, 0}, {8, 0}, {4, -3}, {-15, 15}, {-10, 15}, {-5, 15}, {0, 15}, {5, 15}};
  const std::vector<std::uint8_t> active{1, 1, 0, 0, 0, 0, 0, 0};
  const TeamFlags team{active, {}};
  for (int t = 0; t < 6; ++t) {
    // odd t: 1 at (8, -6), the segment 0-1 (length 10 = R) passes through 2's centre (4, -3)
    pos[1] = (t % 2) ? Vec2(8, -6) : Vec2(8, 0);
    const CertificateResult res = c.configuration(t, pos, team);
    expect_same(res, certify_configuration<2>(w, def, t, pos, team), t, "mover sight");
    EXPECT_EQ(res.ok(), t % 2 == 0) << t;
    if (t % 2) {
      EXPECT_EQ(res.violation.kind, VK::SensingDisconnected) << t;
    }
  }
}

// A push that keeps its places but relabels the robots on them, and disconnects the sensing
// graph (a wall between two clusters, a bridge robot that leaves): the two old sight edges that
// crossed the cut are now between places whose edge never had sight, verdicts the check takes
// over by place. It must count them as lost sight lines, or it reports the step clean.
//
//   a2 (-3, 4) -- m (0, 11.5) -- b1 (3, 4)     robots 0 a1, 1 a2, 2 m, 3 b1, 4 b2, then
//   a1 (-3,-4)   | wall x = 0 |  b2 (3,-4)     3 a1, 1 a2, 2 n (-6, 0), 0 b1, 4 b2
TEST(CertificateIncremental, RelabelledEdgesThatLoseSightDisconnect) {
  Polygon wall{{{-0.25, -10}, {0.25, -10}, {0.25, 10}, {-0.25, 10}}, {}};
  const World2 w = World2::create(Aabb2{{-20, -20}, {20, 20}}, {wall}, "relabel");
  const CertDef def{.R = 10, .r = 1};
  Certifier<2> c(w, def);
  const Vec2 a1(-3, -4), a2(-3, 4), m(0, 11.5), b1(3, 4), b2(3, -4), n(-6, 0);
  std::vector<Vec2> pos{a1, a2, m, b1, b2};
  for (int k = 0; k < 9; ++k) pos.push_back(Vec2(-16 + 4 * k, -18));  // failed robots, far away
  std::vector<std::uint8_t> active(pos.size(), 0);
  for (int k = 0; k < 5; ++k) active[static_cast<std::size_t>(k)] = 1;
  const TeamFlags team{active, {}};
  const CertificateResult first = c.configuration(0, pos, team);
  expect_same(first, certify_configuration<2>(w, def, 0, pos, team), 0, "before");
  ASSERT_TRUE(first.ok()) << first.violation.detail;
  pos[0] = b1;
  pos[3] = a1;
  pos[2] = n;
  const CertificateResult want = certify_configuration<2>(w, def, 1, pos, team);
  ASSERT_FALSE(want.ok());
  EXPECT_EQ(want.violation.kind, VK::SensingDisconnected) << want.violation.detail;
  expect_same(c.configuration(1, pos, team), want, 1, "relabelled");
}

}  // namespace
}  // namespace ripsnav
