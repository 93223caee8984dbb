// Actuator::sent_all (agent_commit.cpp): a robot says when it has sent everything of its epoch,
// Decide for every robot once it passed DECIDE on and its token work is over, Path for
// the push's robots after their last path message. The DDS world takes each robot's message
// counts then instead of asking after the step, so no message may follow the last word.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "coordination/decentralized/decentralized.hpp"
#include "coordination/mission/placement.hpp"
#include "coordination/mission/world_env.hpp"
#include "geometry/rng.hpp"
#include "maps/generators.hpp"

namespace ripsnav {
namespace {

// Seeded missions on the thesis maps with the three aggregation trees (DFS; echo with the token
// always; echo with the token only when needed, where the token may still run after DECIDE)
// and five latency laws, lossless: every step, every robot said Decide, every robot of the push
// said Path, and nobody sent a message after its last word.
TEST(AgentSentAll, NoMessageFollowsARobotsLastWord) {
  static const char* maps[] = {"thesis-free", "thesis-sparse", "thesis-dense"};
  static const char* lat[] = {"const:0", "const:1", "uniform:0.1:1.0", "uniform:0:5", "exp:0.5"};
  struct MapOf {
    Generated<2> g;
    std::unique_ptr<WorldEnvironment<2>> env;
    std::unique_ptr<GoalHeuristic<2>> h;
  };
  std::map<std::string, std::unique_ptr<MapOf>> worlds;
  Rng rng(2512);
  int steps = 0, moved = 0, long_paths = 0, fixed = 0;
  for (int k = 0; k < 24; ++k) {
    const char* map = maps[rng.below(3)];
    const std::uint64_t map_seed = 1 + rng.below(2);
    const int robots = 6 + static_cast<int>(rng.below(30));
    const std::uint64_t place = 1 + rng.below(1000);
    const char* latency = lat[rng.below(5)];
    const int tree = k % 3;  // 0 DFS, 1 echo and token, 2 echo and token when needed
    auto& w = worlds[std::string(map) + "/" + std::to_string(map_seed)];
    if (!w) {
      w = std::make_unique<MapOf>(MapOf{generate2(GeneratorDef{map, map_seed, 1.0}), nullptr, nullptr});
      w->env = std::make_unique<WorldEnvironment<2>>(w->g.world, w->g.r, w->g.R);
      w->h = make_geodesic<2>(*w->env, w->g.goal, {}, w->g.r);
    }
    const RobotDef robot{w->g.r, 1.0};
    PlacementDef pd;
    pd.count = robots;
    pd.seed = place;
    std::vector<Vec<2>> pos = place_robots<2>(pd, w->g.start, w->g.R, robot, *w->env);
    PlannerDef def;
    def.R = w->g.R;
    def.delta = std::max(w->g.r, 0.15 * w->g.R);
    DecentralizedDef dd;
    dd.net.latency = parse_latency(latency);
    dd.net.seed = place;
    dd.echo_tree = tree != 0;
    dd.token_when_needed = tree == 2;
    DecentralizedPlanner<2> dec(def, robot, *w->env, dd);
    dec.set_heuristic(w->h.get());
    for (int s = 0; s < 8; ++s) {
      SCOPED_TRACE(testing::Message() << map << " map seed " << map_seed << " N " << robots << " placement "
                                      << place << " " << latency << " tree " << tree << " step " << s);
      const StepPlan<2> plan = dec.plan(pos);
      ASSERT_NE(plan.status, PlanStatus::Cancelled);
      const auto c = dec.sent_check();
      EXPECT_EQ(c.no_decide, 0);
      EXPECT_EQ(c.no_path, 0);
      EXPECT_EQ(c.late, 0u);
      ++steps;
      if (plan.status != PlanStatus::Moved) {
        ++fixed;
        break;
      }
      ++moved;
      long_paths += plan.path.size() > 2 ? 1 : 0;
      for (const auto& mv : plan.moves) pos[static_cast<std::size_t>(mv.robot)] = mv.to;
    }
  }
  std::printf("steps %d: moved %d (paths of 3 or more robots %d), fixed points %d\n", steps, moved,
              long_paths, fixed);
  EXPECT_GT(moved, 100);
  EXPECT_GT(long_paths, 20);
}

// A team of one: it decides alone (a fixed point or a one-robot push) and says so.
TEST(AgentSentAll, ALoneRobotSaysItsWord) {
  const World2 world = World2::create(Aabb2{{-50, -50}, {50, 1050}}, {}, "test");
  WorldEnvironment<2> env(world, 1.0, 10.0);
  auto h = make_euclidean<2>(Vec2(0, 1000));
  PlannerDef def;
  def.R = 10;
  def.delta = 1.5;
  DecentralizedDef dd;
  dd.echo_tree = true;
  DecentralizedPlanner<2> dec(def, RobotDef{}, env, dd);
  dec.set_heuristic(h.get());
  const std::vector<Vec2> pos = {Vec2(0, 0)};
  const StepPlan<2> plan = dec.plan(pos);
  ASSERT_NE(plan.status, PlanStatus::Cancelled);
  const auto c = dec.sent_check();
  EXPECT_EQ(c.no_decide, 0);
  EXPECT_EQ(c.no_path, 0);
  EXPECT_EQ(c.late, 0u);
}

}  // namespace
}  // namespace ripsnav
