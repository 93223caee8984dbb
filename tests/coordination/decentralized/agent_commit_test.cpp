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
#include "coordination/planner/planner.hpp"
#include "coordination/mission/placement.hpp"
#include "coordination/mission/world_env.hpp"
#include "geometry/rng.hpp"
#include "maps/generators.hpp"
#include "tests/coordination/decentralized/thesis_maps.hpp"

namespace ripsnav {
namespace {

void expect_every_word_last(const DecentralizedPlanner<2>::SentCheck& c) {
  EXPECT_EQ(c.no_decide, 0);
  EXPECT_EQ(c.no_path, 0);
  EXPECT_EQ(c.late, 0u);
}

// Seeded missions on the thesis maps with the three aggregation trees (DFS; echo with the token
// always; echo with the token only when needed, where the token may still run after DECIDE)
// and five latency laws, lossless: every step, every robot said Decide, every robot of the push
// said Path, and nobody sent a message after its last word.
TEST(AgentSentAll, NoMessageFollowsARobotsLastWord) {
  test::ThesisMaps worlds;
  Rng rng(2512);
  int steps = 0, moved = 0, long_paths = 0, fixed = 0;
  for (int k = 0; k < 24; ++k) {
    const char* map = test::kThesisMaps[rng.below(3)];
    const std::uint64_t map_seed = 1 + rng.below(2);
    const int robots = 6 + static_cast<int>(rng.below(30));
    const std::uint64_t place = 1 + rng.below(1000);
    const char* latency = test::kLatencies[rng.below(5)];
    const int tree = k % 3;  // 0 DFS, 1 echo and token, 2 echo and token when needed
    test::ThesisMap* w = &worlds.get(map, map_seed);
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
      expect_every_word_last(dec.sent_check());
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

// Hand-built teams on an empty strip, with both trees: a lone robot (a fixed point it decides
// alone), a pair, a chain of three (its middle is a cut vertex) and a square (no cut vertex):
// the centralized planner's decision, every robot says its word, the push's robots their
// second, and nothing follows.
TEST(AgentSentAll, HandBuiltTeamsSayTheirWords) {
  test::OpenStrip strip;
  const std::vector<std::vector<Vec2>> teams = {
      {{0, 0}}, {{0, 0}, {0, 8}}, {{0, 0}, {0, 8}, {0, 16}}, {{0, 0}, {8, 0}, {8, 8}, {0, 8}}};
  int moved = 0;
  for (const bool echo : {false, true})
    for (const auto& team : teams) {
      SCOPED_TRACE(testing::Message() << team.size() << " robots, echo tree " << echo);
      DecentralizedDef dd;
      dd.echo_tree = echo;
      DecentralizedPlanner<2> dec(strip.def, RobotDef{}, strip.env, dd);
      dec.set_heuristic(strip.h.get());
      const StepPlan<2> plan = dec.plan(team);
      Planner<2> central(strip.def, RobotDef{}, strip.env);
      central.set_heuristic(strip.h.get());
      const StepPlan<2> c = central.plan(team);
      ASSERT_EQ(plan.status, c.status);  // a lone robot has no candidate: a fixed point
      EXPECT_EQ(plan.path, c.path);
      moved += plan.status == PlanStatus::Moved ? 1 : 0;
      expect_every_word_last(dec.sent_check());
    }
  EXPECT_EQ(moved, 6);
}

}  // namespace
}  // namespace ripsnav
