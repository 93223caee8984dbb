#include "coordination/mission/mission.hpp"

#include <gtest/gtest.h>

#include <random>
#include <set>

#include "coordination/mission/certificate.hpp"
#include "coordination/mission/placement.hpp"
#include "coordination/planner/planner.hpp"
#include "geometry/predicates.hpp"
#include "tests/coordination/test_env.hpp"
#include "topology/graph.hpp"
#include "topology/rips.hpp"

namespace ripsnav {
namespace {

template <int D>
struct MemorySink final : MissionSink<D> {
  std::vector<std::vector<Vec<D>>> traj;
  std::vector<std::vector<RobotState>> states;
  std::vector<std::string> kinds;
  std::vector<std::string> events;
  std::vector<std::string> warnings;
  MissionSummary summary;
  void begin(std::span<const Vec<D>> pos, std::span<const RobotState> st) override {
    traj.emplace_back(pos.begin(), pos.end());
    states.emplace_back(st.begin(), st.end());
  }
  void step(const StepPlan<D>& plan, const StepStats&, std::span<const Vec<D>> pos,
            std::span<const RobotState> st) override {
    traj.emplace_back(pos.begin(), pos.end());
    states.emplace_back(st.begin(), st.end());
    kinds.push_back(plan.status == PlanStatus::Moved ? to_string(plan.kind) : "none");
  }
  void event(const std::string& e) override { events.push_back(e); }
  void warning(const std::string& w) override { warnings.push_back(w); }
  void violation(int, const CertifyResult<D>&, std::span<const Vec<D>>, std::span<const Vec<D>>) override {}
  void finish(const MissionSummary& s) override { summary = s; }
  bool has_event(const std::string& prefix) const {
    for (const auto& e : events)
      if (e.rfind(prefix, 0) == 0) return true;
    return false;
  }
};

// Minimal independent check for the free box: 2r separation between all bodies and the
// communication graph of the active robots connected (within each declared group).
template <int D>
CertifyFn<D> simple_certificate(double R, double r) {
  return [R, r](int, std::span<const Vec<D>>, std::span<const Move<D>>,
                std::span<const Vec<D>> after, const TeamFlags& team) {
    CertifyResult<D> res;
    const auto on = [&](std::size_t i) { return team.active.empty() || team.active[i] != 0; };
    const auto group = [&](std::size_t i) {
      return team.partition.empty() ? 0 : team.partition[i];
    };
    std::vector<int> ids;
    for (std::size_t i = 0; i < after.size(); ++i)
      if (on(i)) ids.push_back(static_cast<int>(i));
    std::vector<std::array<int, 2>> edges;
    for (std::size_t a = 0; a < ids.size(); ++a)
      for (std::size_t b = a + 1; b < ids.size(); ++b) {
        const auto i = static_cast<std::size_t>(ids[a]), j = static_cast<std::size_t>(ids[b]);
        if (group(i) == group(j) && compare_distance<D>(after[i], after[j], R) != Sign::Positive)
          edges.push_back({static_cast<int>(a), static_cast<int>(b)});
      }
    std::vector<int> label;
    std::set<int> groups;
    for (const int i : ids) groups.insert(group(static_cast<std::size_t>(i)));
    if (connected_components(CsrGraph::from_edges(static_cast<int>(ids.size()), edges), label) !=
        static_cast<int>(groups.size())) {
      res.ok = false;
      res.kind = "comm_disconnected";
    }
    for (std::size_t i = 0; i < after.size(); ++i)
      for (std::size_t j = i + 1; j < after.size(); ++j)
        if (compare_distance<D>(after[i], after[j], 2 * r) == Sign::Negative) {
          res.ok = false;
          res.kind = "collision";
        }
    return res;
  };
}

// The centralized Planner for def (the mission has no default planner).
std::function<std::unique_ptr<StepPlanner<2>>(Environment<2>&)> centralized_planner(const MissionDef<2>& def) {
  return [&def](Environment<2>& e) -> std::unique_ptr<StepPlanner<2>> {
    return std::make_unique<Planner<2>>(def.planner, def.robot, e);
  };
}

// min(R, closest pair) exactly, whether or not some pair is closer than the R / 4 probe.
template <int D>
void expect_min_separation_exact(std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  const double R = 10;
  for (int rep = 0; rep < 60; ++rep) {
    const int n = 2 + rep * 3;
    const double side = 3.0 + static_cast<double>(rep % 6) * static_cast<double>(n);  // dense .. sparse
    std::uniform_real_distribution<double> u(0, side);
    std::vector<Vec<D>> pos(static_cast<std::size_t>(n));
    for (auto& p : pos)
      for (int d = 0; d < D; ++d) p[d] = u(rng);
    double want = R;
    for (int i = 0; i < n; ++i)
      for (int j = i + 1; j < n; ++j) want = std::min(want, (pos[i] - pos[j]).norm());
    EXPECT_EQ(min_separation<D>(pos, R), want) << rep;
    for (const double probe : {0.5, 2.0, 9.0, 100.0}) EXPECT_EQ(min_separation<D>(pos, R, probe), want) << rep;
  }
  // A lattice of spacing 3 (> R / 4) and one of spacing 11 (> R): the probe finds nothing.
  for (const double a : {3.0, 11.0}) {
    std::vector<Vec<D>> pos;
    for (int i = 0; i < 4; ++i)
      for (int j = 0; j < 4; ++j) {
        Vec<D> p = Vec<D>::Zero();
        p[0] = a * i;
        p[1] = a * j;
        pos.push_back(p);
      }
    EXPECT_EQ(min_separation<D>(pos, R), std::min(R, a));
  }
}

TEST(Mission, MinSeparationIsTheClosestPairCappedAtR) {
  expect_min_separation_exact<2>(5);
  expect_min_separation_exact<3>(6);
}

// The tracker gives min_separation's value bit for bit through rounds of moves: movers onto
// another robot (separation 0) and, the round after, the same movers away again (the closest
// pair breaks up: its unmoved end must look again), movers to exactly R from a robot, a round
// where everyone moves, a team that grows (a fresh start), and a different R. Then a hand-built
// case: the closest pair separates by one robot's move.
template <int D>
void expect_tracker_equals_min_separation(std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0, 40.0);
  std::vector<Vec<D>> pos(300);
  for (auto& p : pos)
    for (int d = 0; d < D; ++d) p[d] = u(rng);
  SeparationTracker<D> t;
  std::vector<std::size_t> last;
  for (int round = 0; round < 40; ++round) {
    const double R = round < 30 ? 10.0 : 7.5;
    if (round == 20) pos.push_back(pos[0] + Vec<D>::Constant(0.25));  // grows
    std::vector<std::size_t> movers;
    if (round % 4 == 2) {
      movers = last;
    } else {
      const std::size_t every = round == 10 ? 1 : 25;
      for (std::size_t i = static_cast<std::size_t>(round) % 7; i < pos.size(); i += every)
        movers.push_back(i);
    }
    for (const std::size_t i : movers) {
      const std::size_t j = static_cast<std::size_t>(rng() % pos.size());
      if (round % 4 == 1) {
        pos[i] = pos[j];
      } else if (round % 4 == 3) {
        pos[i] = pos[j];
        pos[i][0] += R;
      } else {
        for (int d = 0; d < D; ++d) pos[i][d] = u(rng);
      }
    }
    last = movers;
    ASSERT_EQ(t.update(pos, R), min_separation<D>(pos, R)) << round;
  }
  std::vector<Vec<D>> three(3, Vec<D>::Zero());
  three[1][0] = 1.0;
  three[2][0] = 4.0;
  SeparationTracker<D> h;
  EXPECT_EQ(h.update(three, 10.0), 1.0);
  three[0][0] = -5.0;  // 0 leaves 1, which keeps its place: now 1-2 at 3
  EXPECT_EQ(h.update(three, 10.0), 3.0);
  three[2][0] = 20.0;  // 2 leaves too: 0-1 at 6
  EXPECT_EQ(h.update(three, 10.0), 6.0);
  three[1][0] = 30.0;  // nobody within R
  EXPECT_EQ(h.update(three, 10.0), 10.0);
}

TEST(Mission, SeparationTrackerEqualsMinSeparation) {
  expect_tracker_equals_min_separation<2>(7);
  expect_tracker_equals_min_separation<3>(8);
}

TEST(Mission, FreeBoxTeamReachesGoal2D) {
  test::FreeBox<2> env(200, 1.0);
  MissionDef<2> def;
  def.make_planner = centralized_planner(def);
  def.goal = Vec2(0, 120);
  def.goal_radius = goal_radius_auto(2, 20, def.planner.R - def.planner.delta);
  def.max_steps = 2000;
  PlacementDef pd;
  pd.count = 20;
  auto pos = place_robots<2>(pd, Vec2(0, 0), def.planner.R, def.robot, env);
  auto h = make_euclidean<2>(def.goal);
  MemorySink<2> sink;
  const auto s = run_mission<2>(def, env, *h, pos, simple_certificate<2>(def.planner.R, 1.0), sink);
  EXPECT_EQ(s.status, MissionStatus::Reached) << to_string(s.status);
  EXPECT_EQ(s.violations, 0);
  EXPECT_LE(s.final_mean_distance, def.goal_radius);
  EXPECT_EQ(static_cast<int>(sink.traj.size()), s.steps + 1);
}

// Counts the plans its Planner makes (a plan made ahead of a failed step is one of them).
struct CountingPlanner final : StepPlanner<2> {
  Planner<2> inner;
  int* plans;
  CountingPlanner(const MissionDef<2>& def, Environment<2>& e, int* count)
      : inner(def.planner, def.robot, e), plans(count) {}
  void set_heuristic(const GoalHeuristic<2>* h) override { inner.set_heuristic(h); }
  StepPlan<2> plan(std::span<const Vec2> pos, bool record) override {
    ++*plans;
    return inner.plan(pos, record);
  }
};

// With the certificate beside the next plan (MissionDef::overlap_certificate) every record,
// event and summary figure is the same as one step after the other, also when a step fails the
// certificate: the mission ends there, and the plan made ahead of it is dropped.
TEST(Mission, CertificateBesideTheNextPlanGivesTheSameRun) {
  test::FreeBox<2> env(200, 1.0);
  PlacementDef pd;
  pd.count = 20;
  MissionDef<2> base;
  const auto pos = place_robots<2>(pd, Vec2(0, 0), base.planner.R, base.robot, env);
  for (const int fail_at : {0, 9}) {
    SCOPED_TRACE(fail_at);
    std::vector<MemorySink<2>> sinks(2);
    std::vector<MissionSummary> sums;
    std::vector<int> plans(2, 0);
    for (int overlap = 0; overlap < 2; ++overlap) {
      MissionDef<2> def;
      def.goal = Vec2(0, 120);
      def.goal_radius = goal_radius_auto(2, 20, def.planner.R - def.planner.delta);
      def.max_steps = 2000;
      def.overlap_certificate = overlap == 1;
      int* count = &plans[static_cast<std::size_t>(overlap)];
      def.make_planner = [&def, count](Environment<2>& e) -> std::unique_ptr<StepPlanner<2>> {
        return std::make_unique<CountingPlanner>(def, e, count);
      };
      const CertifyFn<2> inner = simple_certificate<2>(def.planner.R, 1.0);
      const CertifyFn<2> cert = [&inner, fail_at](int step, std::span<const Vec2> b,
                                                  std::span<const Move<2>> m, std::span<const Vec2> a,
                                                  const TeamFlags& f) {
        CertifyResult<2> r = inner(step, b, m, a, f);
        if (step == fail_at) {
          r.ok = false;
          r.kind = "injected";
        }
        return r;
      };
      auto h = make_euclidean<2>(def.goal);
      sums.push_back(run_mission<2>(def, env, *h, pos, cert, sinks[static_cast<std::size_t>(overlap)]));
    }
    const MissionSummary& a = sums[0];
    const MissionSummary& b = sums[1];
    EXPECT_EQ(a.status, fail_at > 0 ? MissionStatus::Violation : MissionStatus::Reached);
    EXPECT_EQ(a.status, b.status);
    EXPECT_EQ(a.steps, b.steps);
    EXPECT_EQ(a.violations, b.violations);
    EXPECT_EQ(a.makespan_s, b.makespan_s);
    EXPECT_EQ(a.pushes_total, b.pushes_total);
    EXPECT_EQ(a.min_separation, b.min_separation);
    EXPECT_EQ(a.min_clearance, b.min_clearance);
    EXPECT_EQ(sinks[0].traj, sinks[1].traj);
    EXPECT_EQ(sinks[0].kinds, sinks[1].kinds);
    EXPECT_EQ(sinks[0].events, sinks[1].events);
    if (fail_at > 0) {
      EXPECT_EQ(a.steps, fail_at);
    }
    EXPECT_GT(a.steps, 5);
    // Ahead, the step after the last one recorded (gathered, or failed) was planned too.
    EXPECT_EQ(plans[0], a.steps);
    EXPECT_EQ(plans[1], a.steps + 1);
  }
}

// --- Scenario events -------------------------------------------------------------------------

// A small free-box mission with events: 12 robots from the origin towards `goal`.
struct EventMission {
  test::FreeBox<2> env{200, 1.0};
  MissionDef<2> def;
  std::vector<Vec2> start;
  MemorySink<2> sink;
  HeuristicFn<2> heuristic_for = [](const Vec2& g) { return make_euclidean<2>(g); };

  explicit EventMission(int n = 12, Vec2 goal = Vec2(0, 60)) {
    def.make_planner = centralized_planner(def);
    def.goal = goal;
    def.goal_radius = goal_radius_auto(2, n + 4, def.planner.R - def.planner.delta);
    def.max_steps = 1500;
    PlacementDef pd;
    pd.count = n;
    start = place_robots<2>(pd, Vec2(0, 0), def.planner.R, def.robot, env);
  }
  MissionSummary run() {
    auto h = make_euclidean<2>(def.goal);
    return run_mission<2>(def, env, *h, start, simple_certificate<2>(def.planner.R, 1.0), sink,
                          nullptr, heuristic_for);
  }
  // The team's sensing graph stays connected without robot `id`.
  bool removable(int id) {
    std::vector<std::uint8_t> active(start.size(), 1);
    active[static_cast<std::size_t>(id)] = 0;
    const auto label = sensing_components<2>(start, active, def.planner.R, env);
    return *std::max_element(label.begin(), label.end()) == 0;
  }
};

MissionEvent<2> fail_at(int step, std::vector<int> ids) {
  MissionEvent<2> e;
  e.kind = MissionEventKind::Fail;
  e.step = step;
  e.robots = std::move(ids);
  return e;
}

TEST(MissionEvents, FailureThatKeepsTheTeamConnectedStillReaches) {
  EventMission m;
  int id = 0;
  while (!m.removable(id)) ++id;
  m.def.events = {fail_at(3, {id})};
  const auto s = m.run();
  EXPECT_EQ(s.status, MissionStatus::Reached) << to_string(s.status);
  EXPECT_EQ(s.violations, 0);
  EXPECT_TRUE(
      m.sink.has_event(R"({"event":"fail","step":3,"robots":[)" + std::to_string(id) + "]}"));
  const auto k = static_cast<std::size_t>(id);
  ASSERT_GT(m.sink.traj.size(), 4u);
  for (std::size_t t = 0; t < m.sink.traj.size(); ++t) {
    ASSERT_EQ(m.sink.traj[t].size(), m.start.size());  // failed robots stay in every step
    EXPECT_EQ(m.sink.states[t][k], t >= 3 ? RobotState::Failed : RobotState::Active) << t;
    if (t >= 3) {
      EXPECT_EQ(m.sink.traj[t][k], m.sink.traj[2][k]) << "a failed robot stands still";
    }
  }
  // The team left it behind: the mean (of the active robots) is within the goal radius, the
  // failed robot is not.
  EXPECT_LE(s.final_mean_distance, m.def.goal_radius);
  EXPECT_GT((m.sink.traj.back()[k] - m.def.goal).norm(), m.def.goal_radius);
}

TEST(MissionEvents, CountPicksAreSeeded) {
  EventMission a, b, c;
  MissionEvent<2> e = fail_at(2, {});
  e.count = 2;
  a.def.events = b.def.events = c.def.events = {e};
  c.def.event_seed = 7;
  a.run();
  b.run();
  c.run();
  ASSERT_TRUE(a.sink.has_event(R"({"event":"fail","step":2)"));
  EXPECT_EQ(a.sink.events, b.sink.events);
  EXPECT_EQ(a.sink.traj, b.sink.traj);
  EXPECT_NE(a.sink.events[1], c.sink.events[1]);  // other robots fail with another seed
}

// A line is a chain of articulation robots. With spacing 8 (R = 10) losing the middle robot cuts
// the communication graph; with spacing 4 its neighbours stay within R, but its body still blocks
// the line between them: the sensing graph splits, which also ends the mission partitioned.
TEST(MissionEvents, FailureOfABridgeRobotPartitions) {
  for (const double spacing : {8.0, 4.0}) {
    EventMission m;
    m.start.clear();
    for (int i = 0; i < 5; ++i) m.start.push_back(Vec2(spacing * i, 0));
    m.def.events = {fail_at(2, {2})};
    const auto s = m.run();
    EXPECT_EQ(s.status, MissionStatus::Partitioned) << spacing << ": " << to_string(s.status);
    EXPECT_EQ(s.violations, 0);
    EXPECT_EQ(s.steps, 2);
    EXPECT_TRUE(m.sink.has_event(R"({"event":"partitioned","step":2,"components":2})")) << spacing;
    ASSERT_EQ(m.sink.traj.size(), 3u);  // step 2 is recorded: the failure shows, nothing moved
    EXPECT_EQ(m.sink.traj[2], m.sink.traj[1]);
    EXPECT_EQ(m.sink.kinds.back(), "none");
    EXPECT_EQ(m.sink.states[2][2], RobotState::Failed);
    const std::vector<std::uint8_t> active{1, 1, 0, 1, 1};
    EXPECT_EQ(communication_components<2>(m.sink.traj[2], 10.0, active)[3], spacing == 8.0 ? 1 : 0);
  }
}

TEST(MissionEvents, FailingEveryRobotStalls) {
  EventMission m(3);
  m.def.events = {fail_at(1, {0, 1, 2})};
  EXPECT_EQ(m.run().status, MissionStatus::Stalled);
  EXPECT_TRUE(m.sink.has_event(R"({"event":"no_active_robots","step":1})"));
}

TEST(MissionEvents, InsertedRobotsJoinAndReachTheGoal) {
  EventMission m;
  // At step 1 a given position R - delta below the lowest robot (outside the team); at step 4
  // `count` more, placed next to the team.
  const auto low = *std::min_element(m.start.begin(), m.start.end(),
                                     [](const Vec2& a, const Vec2& b) { return a[1] < b[1]; });
  MissionEvent<2> given;
  given.kind = MissionEventKind::Insert;
  given.step = 1;
  given.positions = {low - Vec2(0, 8.5)};
  MissionEvent<2> counted = given;
  counted.step = 4;
  counted.positions.clear();
  counted.count = 3;
  m.def.events = {given, counted};
  const auto s = m.run();
  EXPECT_EQ(s.status, MissionStatus::Reached) << to_string(s.status);
  EXPECT_EQ(s.violations, 0);
  EXPECT_EQ(s.robots, 16);
  EXPECT_TRUE(m.sink.warnings.empty()) << m.sink.warnings.front();
  EXPECT_TRUE(m.sink.has_event(R"({"event":"insert","step":1,"robots":[12],)"));
  EXPECT_TRUE(m.sink.has_event(R"({"event":"insert","step":4,"robots":[13,14,15],)"));
  const double R = m.def.planner.R;
  for (std::size_t t = 0; t < m.sink.traj.size(); ++t) {
    const auto& p = m.sink.traj[t];
    ASSERT_EQ(p.size(), t < 1   ? 12u
                        : t < 4 ? 13u
                                : 16u)
        << "inserted robots appear from their step on";
    // Every robot, the new ones included, stays within R of another one.
    for (std::size_t i = 0; i < p.size(); ++i) {
      bool linked = false;
      for (std::size_t j = 0; j < p.size() && !linked; ++j)
        linked = j != i && (p[i] - p[j]).norm() <= R;
      EXPECT_TRUE(linked) << "robot " << i << " at step " << t;
    }
  }
  EXPECT_EQ(m.sink.states[1][12], RobotState::Active);
  for (std::size_t i = 12; i < 16; ++i)
    EXPECT_LE((m.sink.traj.back()[i] - m.def.goal).norm(), m.def.goal_radius) << "robot " << i;
}

TEST(MissionEvents, BadInsertPositionsAreRefused) {
  EventMission m;
  MissionEvent<2> e;
  e.kind = MissionEventKind::Insert;
  e.step = 2;
  e.positions = {m.start[0] + Vec2(0.5, 0), Vec2(150, 150), Vec2(199.5, 0)};
  m.def.events = {e};
  const auto s = m.run();
  EXPECT_EQ(s.status, MissionStatus::Reached);
  EXPECT_EQ(s.robots, 12);
  ASSERT_EQ(m.sink.warnings.size(), 3u);
  EXPECT_NE(m.sink.warnings[0].find("refused: body_overlap"), std::string::npos)
      << m.sink.warnings[0];
  EXPECT_NE(m.sink.warnings[1].find("refused: out_of_range"), std::string::npos);
  EXPECT_NE(m.sink.warnings[2].find("refused: obstacle_or_bounds"), std::string::npos);
  EXPECT_TRUE(m.sink.has_event(
      R"({"event":"insert_refused","step":2,"position":[150,150],"reason":"out_of_range"})"));
  EXPECT_FALSE(m.sink.has_event(R"({"event":"insert",)"));
  for (const auto& p : m.sink.traj) EXPECT_EQ(p.size(), 12u);
}

TEST(MissionEvents, GoalChangeIsFollowed) {
  EventMission m(12, Vec2(0, 80));
  MissionEvent<2> e;
  e.kind = MissionEventKind::Goal;
  e.step = 15;
  e.goal = Vec2(-60, 30);
  m.def.events = {e};
  const auto s = m.run();
  EXPECT_EQ(s.status, MissionStatus::Reached) << to_string(s.status);
  EXPECT_TRUE(m.sink.has_event(R"({"event":"goal","step":15,"position":[-60,30]})"));
  EXPECT_EQ(s.goal, (std::vector<double>{-60, 30}));
  const auto mean_to = [&](std::size_t t) {
    double d = 0;
    for (const auto& p : m.sink.traj[t]) d += (p - e.goal).norm();
    return d / static_cast<double>(m.sink.traj[t].size());
  };
  ASSERT_GT(m.sink.traj.size(), 30u);
  EXPECT_LT(mean_to(m.sink.traj.size() - 1), mean_to(14) - 20);
  EXPECT_LE(s.final_mean_distance, m.def.goal_radius);
  for (const auto& p : m.sink.traj.back()) EXPECT_LE((p - e.goal).norm(), m.def.goal_radius);
}

// The planner sees failed bodies as obstacles: a move or a frontier body keeps 2r from them, and
// they block sight.
TEST(MissionEvents, TeamEnvironmentSeesFailedBodies) {
  test::FreeBox<2> box(100, 1.0);
  TeamEnvironment<2> env(box, 1.0, 10.0);
  const std::vector<Vec2> failed{Vec2(0, 0)};
  EXPECT_TRUE(env.body_fits(Vec2(1.5, 0)));
  env.set_failed(failed);
  EXPECT_FALSE(env.body_fits(Vec2(1.5, 0)));
  EXPECT_TRUE(env.body_fits(Vec2(2, 0)));  // exactly 2r is clean
  EXPECT_FALSE(env.swept_clear(Vec2(-5, 1.5), Vec2(5, 1.5)));
  EXPECT_TRUE(env.swept_clear(Vec2(-5, 2), Vec2(5, 2)));
  EXPECT_FALSE(env.sight_clear(Vec2(-5, 1), Vec2(5, 1)));  // touching blocks sight
  const std::vector<Vec2> active{Vec2(-4, 0), Vec2(4, 0), Vec2(-4, 3), Vec2(4, 3)};
  const std::vector<std::array<int, 2>> edges{{0, 1}, {2, 3}};
  std::vector<std::uint8_t> los;
  env.sensing(active, edges, los);
  EXPECT_EQ(los, (std::vector<std::uint8_t>{0, 1}));
}

TEST(Mission, PlacementIsSeededAndConnected) {
  test::FreeBox<3> env(100, 1.0);
  PlacementDef pd;
  pd.count = 30;
  pd.seed = 5;
  const auto a = place_robots<3>(pd, Vec3::Zero(), 10.0, RobotDef{}, env);
  const auto b = place_robots<3>(pd, Vec3::Zero(), 10.0, RobotDef{}, env);
  ASSERT_EQ(a.size(), 30u);
  EXPECT_EQ(a, b);
  EXPECT_TRUE(team_connected<3>(a, 10.0, env));
  pd.seed = 6;
  EXPECT_NE(place_robots<3>(pd, Vec3::Zero(), 10.0, RobotDef{}, env), a);
}

TEST(Mission, GoalRadiusAutoGrowsWithTeam) {
  EXPECT_NEAR(goal_radius_auto(2, 20, 8.5), std::sqrt(20 * std::sqrt(3.0) / 2 * 72.25 / M_PI) * 1.5, 1e-12);
  EXPECT_LT(goal_radius_auto(2, 20, 8.5), goal_radius_auto(2, 100, 8.5));
  EXPECT_LT(goal_radius_auto(3, 20, 8.5), goal_radius_auto(3, 100, 8.5));
}

}  // namespace
}  // namespace ripsnav
