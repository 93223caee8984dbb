// The DFS token only when needed (AgentDef::token_when_needed, with the echo tree): a robot
// whose sensing neighbours are connected among themselves knows alone it is no cut vertex; the
// echo brings the team's sums and largest h up, and the token runs only when some robot could
// not decide. Same decisions as the token on every step.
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
#include "coordination/planner/planner.hpp"
#include "geometry/rng.hpp"
#include "maps/generators.hpp"
#include "tests/coordination/decentralized/thesis_maps.hpp"

namespace ripsnav {
namespace {

template <int D>
std::vector<Vec<D>> apply(std::vector<Vec<D>> pos, const StepPlan<D>& plan) {
  for (const auto& mv : plan.moves) pos[static_cast<std::size_t>(mv.robot)] = mv.to;
  return pos;
}

DecentralizedDef echo_def(bool when_needed, const char* latency = "const:1", double loss = 0,
                          double dup = 0) {
  DecentralizedDef dd;
  dd.net.latency = parse_latency(latency);
  dd.net.loss = loss;
  dd.net.dup = dup;
  dd.max_attempts = loss > 0 ? 40 : dd.max_attempts;  // a lost HELLO cancels the attempt, not the step
  dd.echo_tree = true;
  dd.token_when_needed = when_needed;
  return dd;
}

struct Hand {
  const char* name;
  std::vector<Vec2> pos;
  bool token;  // some robot cannot tell alone that it is no cut vertex
};

// Hand-built teams on an empty map (R = 10), and whether the root waits for the token: a
// triangle and a clique (every robot sees its neighbours joined: no cut vertex); a chain (its ends
// hear nobody else: the middle robot knows it is a cut vertex); a square of side 7 (its diagonals
// too are edges) with a pendant robot (it hears only its corner: that corner is a cut vertex); a
// square of side 8 and a hexagon of side 8 (no cut vertex, but no robot sees a way around it:
// its neighbours list sight halves to a robot it does not hear), the square with a pendant chain.
TEST(Token, RunsOnlyWhenSomeRobotCannotDecideAlone) {
  test::OpenStrip strip;
  WorldEnvironment<2>& env = strip.env;
  const auto& h = strip.h;
  const PlannerDef& def = strip.def;
  const Hand hands[] = {
      {"triangle", {{0, 0}, {6, 0}, {3, 5}}, false},
      {"clique of 5", {{0, 0}, {4, 0}, {4, 4}, {0, 4}, {2, 6}}, false},
      {"chain", {{0, 0}, {0, 8}, {0, 16}}, false},
      {"square", {{0, 0}, {8, 0}, {8, 8}, {0, 8}}, true},
      {"square with a diagonal", {{0, 0}, {7, 0}, {7, 7}, {0, 7}}, false},
      {"square with a diagonal and a pendant", {{0, 0}, {7, 0}, {7, 7}, {0, 7}, {0, 16}}, false},
      {"hexagon", {{8, 0}, {4, 6.93}, {-4, 6.93}, {-8, 0}, {-4, -6.93}, {4, -6.93}}, true},
      {"square and a pendant chain", {{0, 0}, {8, 0}, {8, 8}, {0, 8}, {0, 16}, {0, 24}}, true},
  };
  for (const Hand& hd : hands) {
    SCOPED_TRACE(hd.name);
    StepPlan<2> plans[2];
    bool token[2] = {};
    double push_ms[2] = {};
    for (int w = 0; w < 2; ++w) {
      DecentralizedPlanner<2> dec(def, RobotDef{}, env, echo_def(w == 1));
      dec.set_heuristic(h.get());
      plans[w] = dec.plan(hd.pos);
      token[w] = dec.batch_stats().token;
      push_ms[w] = dec.push_sim_ms();
    }
    Planner<2> central(def, RobotDef{}, env);
    central.set_heuristic(h.get());
    const StepPlan<2> c = central.plan(hd.pos);
    EXPECT_TRUE(token[0]);  // the root always waits for the token without token_when_needed
    EXPECT_LE(push_ms[1], push_ms[0]);
    EXPECT_EQ(token[1], hd.token);
    for (const StepPlan<2>& p : plans) {
      EXPECT_EQ(p.status, c.status);
      EXPECT_EQ(p.tail, c.tail);
      EXPECT_EQ(p.path, c.path);
      EXPECT_EQ(p.key, c.key);
    }
    EXPECT_EQ(plans[1].net.messages, plans[0].net.messages);  // the token runs, nobody waits
  }
}

// Seeded differential property: random missions (maps, team sizes, placements, latencies, and
// lossy links) decide with the token when needed what they decide with the token always, step
// by step; some steps run the token, some do not.
TEST(Token, WhenNeededDecidesWhatTheTokenDecides) {
  test::ThesisMaps worlds;
  Rng rng(1717);
  int compared = 0, with_token = 0, without = 0;
  for (int k = 0; k < 30; ++k) {
    const char* map = test::kThesisMaps[rng.below(3)];
    const std::uint64_t map_seed = 1 + rng.below(3);
    const int robots = 8 + static_cast<int>(rng.below(40));
    const std::uint64_t place = 1 + rng.below(1000);
    const char* latency = test::kLatencies[rng.below(5)];
    const bool lossy = k % 5 == 4;
    test::ThesisMap* w = &worlds.get(map, map_seed);
    const Generated<2>& g = w->g;
    WorldEnvironment<2>& env = *w->env;
    const auto& h = w->h;
    const RobotDef robot{g.r, 1.0};
    PlacementDef pd;
    pd.count = robots;
    pd.seed = place;
    std::vector<Vec<2>> pos = place_robots<2>(pd, g.start, g.R, robot, env);
    PlannerDef def;
    def.R = g.R;
    def.delta = std::max(g.r, 0.15 * g.R);
    std::unique_ptr<DecentralizedPlanner<2>> dec[2];
    for (int w = 0; w < 2; ++w) {
      DecentralizedDef dd = echo_def(w == 1, latency, lossy ? 0.1 : 0, lossy ? 0.05 : 0);
      dd.net.seed = place;
      dec[w] = std::make_unique<DecentralizedPlanner<2>>(def, robot, env, dd);
      dec[w]->set_heuristic(h.get());
    }
    for (int s = 0; s < 10; ++s) {
      SCOPED_TRACE(testing::Message() << map << " map seed " << map_seed << " N " << robots << " placement "
                                      << place << " " << latency << (lossy ? " lossy" : "") << " step " << s);
      const StepPlan<2> a = dec[0]->plan(pos);
      const StepPlan<2> b = dec[1]->plan(pos);
      ++compared;
      ASSERT_EQ(a.status, b.status);
      (dec[1]->batch_stats().token ? with_token : without) += 1;
      if (a.status != PlanStatus::Moved) break;
      ASSERT_EQ(a.key, b.key);
      ASSERT_EQ(a.tail, b.tail);
      ASSERT_EQ(a.path, b.path);
      ASSERT_EQ(a.moves.size(), b.moves.size());
      for (std::size_t m = 0; m < a.moves.size(); ++m) ASSERT_EQ(a.moves[m].to, b.moves[m].to);
      pos = apply(pos, a);
    }
  }
  std::printf("compared %d steps: token %d, without %d\n", compared, with_token, without);
  EXPECT_GT(compared, 150);
  EXPECT_GT(with_token, 0);
  EXPECT_GT(without, 0);
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0 : v[v.size() / 2];
}

// The figures of README's DDS section: 20 robots of thesis-dense at a constant 1 ms latency,
// 60 steps, the same paths; the median simulated step and messages per robot and step.
TEST(Token, WhenNeededShortensTheSimulatedStep) {
  const Generated<2> g = generate2(GeneratorDef{"thesis-dense", 1, 1.0});
  WorldEnvironment<2> env(g.world, g.r, g.R);
  const auto h = make_geodesic<2>(env, g.goal, {}, g.r);
  const RobotDef robot{g.r, 1.0};
  PlacementDef pd;
  pd.count = 20;
  pd.seed = 1;
  const std::vector<Vec<2>> start = place_robots<2>(pd, g.start, g.R, robot, env);
  PlannerDef def;
  def.R = g.R;
  def.delta = std::max(g.r, 0.15 * g.R);
  std::vector<double> sim[2];
  double messages[2] = {0, 0};
  int tokens = 0;
  std::vector<int> tok;  // steps that waited for the token
  std::vector<std::vector<int>> paths[2];
  for (int w = 0; w < 2; ++w) {
    DecentralizedPlanner<2> dec(def, robot, env, echo_def(w == 1));
    dec.set_heuristic(h.get());
    std::vector<Vec<2>> pos = start;
    for (int s = 0; s < 60; ++s) {
      const StepPlan<2> b = dec.plan(pos);
      if (b.status != PlanStatus::Moved) break;
      sim[w].push_back(dec.push_sim_ms());
      messages[w] += static_cast<double>(b.net.messages);
      if (w == 1) tokens += dec.batch_stats().token;
      if (w == 1) tok.push_back(dec.batch_stats().token);
      paths[w].push_back(b.path);
      pos = apply(pos, b);
    }
  }
  ASSERT_EQ(paths[0], paths[1]);
  double saved = 0;
  for (std::size_t k = 0; k < tok.size(); ++k) {
    if (tok[k]) EXPECT_EQ(sim[1][k], sim[0][k]);  // the same messages in the same order
    else EXPECT_LE(sim[1][k], sim[0][k]);
    saved += sim[0][k] - sim[1][k];
  }
  std::printf("saved %.1f simulated ms over the steps without the token\n", saved);
  EXPECT_GT(saved, 0);
  const double steps = static_cast<double>(paths[0].size());
  std::printf("%zu steps: median simulated ms %.1f -> %.1f, messages per robot and step %.2f -> "
              "%.2f, token waited for in %d\n",
              paths[0].size(), median(sim[0]), median(sim[1]), messages[0] / steps / 20,
              messages[1] / steps / 20, tokens);
  EXPECT_LE(median(sim[1]), median(sim[0]));
  EXPECT_LT(tokens, 60);
}

}  // namespace
}  // namespace ripsnav
