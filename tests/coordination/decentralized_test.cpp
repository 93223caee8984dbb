// The decentralized runtime decides exactly what the centralized planner decides: step by step
// on seeded missions (2D and 3D, with obstacles, under several latency distributions), and
// every sensor query of every agent lies within its range.
#include "coordination/decentralized.hpp"

#include <gtest/gtest.h>

#include "coordination/placement.hpp"
#include "coordination/world_env.hpp"
#include "maps/generators.hpp"

namespace ripsnav {
namespace {

template <int D>
std::vector<Vec<D>> apply(std::vector<Vec<D>> pos, const StepPlan<D>& plan) {
  for (const auto& mv : plan.moves) pos[static_cast<std::size_t>(mv.robot)] = mv.to;
  return pos;
}

struct Case {
  const char* map;
  std::uint64_t map_seed;
  int robots;
  std::uint64_t seed;
  int steps;
  const char* latency;
};

// Runs the centralized planner's mission and, at every step, the decentralized runtime on the
// same positions; asserts equal decisions. Returns the steps that moved.
template <int D>
int expect_equal_decisions(const Case& c) {
  const Generated<D> g = [&] {
    if constexpr (D == 2) return generate2(GeneratorDef{c.map, c.map_seed, 1.0});
    else return generate3(GeneratorDef{c.map, c.map_seed, 1.0});
  }();
  WorldEnvironment<D> env(g.world, g.r, g.R);
  const RobotDef robot{g.r, 1.0};
  PlacementDef pd;
  pd.count = c.robots;
  pd.seed = c.seed;
  std::vector<Vec<D>> pos = place_robots<D>(pd, g.start, g.R, robot, env);
  PlannerDef def;
  def.R = g.R;
  def.delta = std::max(g.r, 0.15 * g.R);
  const auto h = make_geodesic<D>(env, g.goal, {}, g.r);
  Planner<D> central(def, robot, env);
  central.set_heuristic(h.get());
  DecentralizedDef dd;
  dd.net.latency = parse_latency(c.latency);
  dd.net.seed = c.seed * 7919 + c.map_seed;
  DecentralizedPlanner<D> dec(def, robot, env, dd);
  dec.set_heuristic(h.get());
  int moved = 0;
  for (int s = 0; s < c.steps; ++s) {
    SCOPED_TRACE(testing::Message() << c.map << " map seed " << c.map_seed << " N " << c.robots
                                    << " seed " << c.seed << " " << c.latency << " step " << s);
    const StepPlan<D> a = central.plan(pos);
    const StepPlan<D> b = dec.plan(pos);
    EXPECT_EQ(a.status, b.status);
    EXPECT_EQ(a.sensing_components, b.sensing_components);
    EXPECT_EQ(a.comm_components, b.comm_components);
    EXPECT_EQ(a.motion_components, b.motion_components);
    EXPECT_EQ(a.num_fences, b.num_fences);
    if (a.status != b.status) return moved;
    if (a.status != PlanStatus::Moved) break;
    EXPECT_EQ(a.kind, b.kind);
    EXPECT_EQ(a.key, b.key);
    EXPECT_EQ(a.frontier, b.frontier);
    EXPECT_EQ(a.tail, b.tail);
    EXPECT_EQ(a.viewers, b.viewers);
    EXPECT_EQ(a.path, b.path);
    EXPECT_EQ(a.moves.size(), b.moves.size());
    if (a.path != b.path || a.moves.size() != b.moves.size()) return moved;
    for (std::size_t k = 0; k < a.moves.size(); ++k) {
      EXPECT_EQ(a.moves[k].robot, b.moves[k].robot);
      EXPECT_EQ(a.moves[k].from, b.moves[k].from);
      EXPECT_EQ(a.moves[k].to, b.moves[k].to);
    }
    EXPECT_GT(b.net.messages, 0u);
    ++moved;
    pos = apply(pos, a);
  }
  EXPECT_GT(dec.sensor_queries(), 0u);
  EXPECT_EQ(dec.sensor_out_of_range(), 0u);
  return moved;
}

TEST(Decentralized, EqualsCentralizedOnThesisDense) {
  const Case c{"thesis-dense", 1, 20, 1, 40, "uniform:0.1:1.0"};
  EXPECT_GT(expect_equal_decisions<2>(c), 20);
}

TEST(Decentralized, EqualsCentralizedAcrossMapsLatenciesAndDimensions) {
  const Case cases[] = {
      {"thesis-sparse", 2, 50, 3, 60, "const:0"},
      {"thesis-free", 1, 35, 2, 40, "exp:0.5"},
      {"thesis-dense", 3, 100, 4, 40, "uniform:0.1:1.0"},
  };
  for (const Case& c : cases) EXPECT_GT(expect_equal_decisions<2>(c), c.steps / 2);
  const Case c3{"3d-window", 1, 30, 1, 40, "uniform:0.1:1.0"};
  EXPECT_GT(expect_equal_decisions<3>(c3), 20);
}

}  // namespace
}  // namespace ripsnav
