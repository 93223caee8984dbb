#include "coordination/mission.hpp"

#include <gtest/gtest.h>

#include "coordination/placement.hpp"
#include "geometry/predicates.hpp"
#include "test_env.hpp"
#include "topology/graph.hpp"
#include "topology/rips.hpp"

namespace ripsnav {
namespace {

template <int D>
struct MemorySink final : MissionSink<D> {
  std::vector<std::vector<Vec<D>>> traj;
  std::vector<std::string> kinds;
  std::vector<std::string> events;
  MissionSummary summary;
  void begin(std::span<const Vec<D>> pos) override { traj.emplace_back(pos.begin(), pos.end()); }
  void step(const StepPlan<D>& plan, const StepStats&, std::span<const Vec<D>> pos) override {
    traj.emplace_back(pos.begin(), pos.end());
    kinds.push_back(to_string(plan.kind));
  }
  void event(const std::string& e) override { events.push_back(e); }
  void violation(int, const CertifyResult<D>&, std::span<const Vec<D>>, std::span<const Vec<D>>) override {}
  void finish(const MissionSummary& s) override { summary = s; }
};

// Minimal independent check for the free box: communication connected and 2r separation.
template <int D>
CertifyFn<D> simple_certificate(double R, double r) {
  return [R, r](int, std::span<const Vec<D>>, std::span<const Move<D>>, std::span<const Vec<D>> after) {
    CertifyResult<D> res;
    const auto cx = RipsComplex<D>::build(after, R);
    std::vector<int> label;
    if (connected_components(CsrGraph::from_edges(static_cast<int>(after.size()), cx.edges()), label) != 1) {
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

TEST(Mission, FreeBoxTeamReachesGoal2D) {
  test::FreeBox<2> env(200, 1.0);
  MissionDef<2> def;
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
