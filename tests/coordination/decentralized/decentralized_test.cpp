// The decentralized runtime decides exactly what the centralized planner decides: step by step
// on seeded missions (2D and 3D, with obstacles, under several latency distributions), and
// every sensor query of every agent lies within its range.
#include "coordination/decentralized/decentralized.hpp"

#include <gtest/gtest.h>

#include <cstdio>

#include <map>
#include <memory>
#include <string>
#include <tuple>

#include "coordination/mission/placement.hpp"
#include "coordination/planner/planner.hpp"
#include "coordination/mission/world_env.hpp"
#include "geometry/point_grid.hpp"
#include "geometry/predicates.hpp"
#include "geometry/rng.hpp"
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
// same positions; asserts equal decisions. Returns the steps that moved; `skipped` and `dropped`
// (if given) sum the tail searches the root did not flood (BatchStats::floods_skipped) and the
// candidates their owners left out (DecentralizedPlanner::dropped_candidates).
template <int D>
int expect_equal_decisions(const Case& c, int* skipped = nullptr, int* dropped = nullptr) {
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
    if (skipped != nullptr) *skipped += dec.batch_stats().floods_skipped;
    if (dropped != nullptr) *dropped += dec.dropped_candidates();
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

// thesis-sparse's 100-robot mission, seed 1, through its chain phase, a retry pass and a bridge
// pass (steps 220-265): candidates whose viewers sit in a motion component that an earlier flood
// of the step found incapable. Their owners leave them out of QUERY (the robots the flood
// reached are told with the next round), and the root floods none whose viewers all know it or
// that it knows itself; the bridge pass's owners leave out the candidates whose vertices share
// their motion component. The centralized planner's per-component bound skips the same trees:
// the decisions are equal at every step. A root that skipped at any key, not only at keys no
// lower than the failed one, would decide otherwise.
TEST(Decentralized, KnownIncapableComponentsSkipTheirFloods) {
  int skipped = 0, dropped = 0;
  const int moved = expect_equal_decisions<2>({"thesis-sparse", 1, 100, 1, 270, "uniform:0.1:1.0"}, &skipped, &dropped);
  std::printf("moved %d steps, floods skipped %d, candidates dropped by their owners %d\n", moved, skipped, dropped);
  EXPECT_GT(moved, 250);
  EXPECT_GT(skipped, 50);
  EXPECT_GT(dropped, 1000);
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

// A world, its environment and its geodesic heuristic, built once per (map, seed).
template <int D>
struct Site {
  explicit Site(Generated<D> gen) : g(std::move(gen)) {}
  Generated<D> g;
  std::unique_ptr<WorldEnvironment<D>> env;
  std::unique_ptr<GoalHeuristic<D>> h;
};
template <int D>
Site<D>& site(const std::string& map, std::uint64_t seed) {
  static std::map<std::pair<std::string, std::uint64_t>, std::unique_ptr<Site<D>>> cache;
  auto& slot = cache[{map, seed}];
  if (!slot) {
    if constexpr (D == 2) slot = std::make_unique<Site<D>>(generate2(GeneratorDef{map, seed, 1.0}));
    else slot = std::make_unique<Site<D>>(generate3(GeneratorDef{map, seed, 1.0}));
    slot->env = std::make_unique<WorldEnvironment<D>>(slot->g.world, slot->g.r, slot->g.R);
    slot->h = make_geodesic<D>(*slot->env, slot->g.goal, {}, slot->g.r);
  }
  return *slot;
}

// Differential test: seeded random configurations (map, map seed, team size, placement seed,
// latency distribution), each compared step by step for `steps` steps from its placement.
template <int D>
void random_configurations(int count, std::uint64_t seed, int steps, int& compared,
                           Consensus consensus = Consensus::Tree, bool echo_tree = false) {
  static const char* maps2[] = {"thesis-free", "thesis-sparse", "thesis-dense"};
  static const char* lat[] = {"const:0", "const:1", "uniform:0.1:1.0", "uniform:0:5", "exp:0.5"};
  Rng rng(seed);
  for (int k = 0; k < count; ++k) {
    const std::string map = D == 2 ? maps2[rng.below(3)] : "3d-window";
    const std::uint64_t map_seed = 1 + rng.below(3);
    const int robots = 8 + static_cast<int>(rng.below(D == 2 ? 53 : 33));
    const std::uint64_t place = 1 + rng.below(1000);
    const char* latency = lat[rng.below(5)];
    Site<D>& st = site<D>(map, map_seed);
    const RobotDef robot{st.g.r, 1.0};
    PlacementDef pd;
    pd.count = robots;
    pd.seed = place;
    std::vector<Vec<D>> pos = place_robots<D>(pd, st.g.start, st.g.R, robot, *st.env);
    PlannerDef def;
    def.R = st.g.R;
    def.delta = std::max(st.g.r, 0.15 * st.g.R);
    Planner<D> central(def, robot, *st.env);
    central.set_heuristic(st.h.get());
    DecentralizedDef dd;
    dd.net.latency = parse_latency(latency);
    dd.net.seed = place;
    dd.consensus = consensus;
    dd.echo_tree = echo_tree;
    DecentralizedPlanner<D> dec(def, robot, *st.env, dd);
    dec.set_heuristic(st.h.get());
    for (int s = 0; s < steps; ++s) {
      SCOPED_TRACE(testing::Message() << map << " map seed " << map_seed << " N " << robots
                                      << " placement " << place << " " << latency << " step " << s);
      const StepPlan<D> a = central.plan(pos);
      const StepPlan<D> b = dec.plan(pos);
      ++compared;
      ASSERT_EQ(a.status, b.status);
      if (a.status != PlanStatus::Moved) break;
      ASSERT_EQ(a.key, b.key);
      ASSERT_EQ(a.frontier, b.frontier);
      ASSERT_EQ(a.tail, b.tail);
      ASSERT_EQ(a.viewers, b.viewers);
      ASSERT_EQ(a.path, b.path);
      ASSERT_EQ(a.moves.size(), b.moves.size());
      for (std::size_t m = 0; m < a.moves.size(); ++m) ASSERT_EQ(a.moves[m].to, b.moves[m].to);
      pos = apply(pos, a);
    }
    EXPECT_EQ(dec.sensor_out_of_range(), 0u);
  }
}

// The full 200 in the normal build; under the sanitizers (CI stage 2, ~10x slower) a seeded
// quarter of them, the same code paths.
#if defined(__SANITIZE_ADDRESS__)
constexpr int kConfigDivisor = 4;
#else
constexpr int kConfigDivisor = 1;
#endif

TEST(Decentralized, DifferentialTwoHundredRandomConfigurations) {
  int compared = 0;
  random_configurations<2>(160 / kConfigDivisor, 11, 12, compared);
  random_configurations<3>(40 / kConfigDivisor, 12, 12, compared);
  EXPECT_GT(compared, 200 / kConfigDivisor * 6);  // most configurations move for many steps
}

// Loss and duplication only delay or cancel a step: every step the runtime finishes decides what
// the centralized planner decides, and a cancelled step moves nobody. With the default retries
// the lossy run finishes every step; with two attempts per message many steps are cancelled.
void expect_lossy_steps_safe(double loss, double dup, int attempts, int& moved, int& cancelled,
                             Consensus consensus = Consensus::Tree, bool echo_tree = false) {
  Site<2>& st = site<2>("thesis-dense", 1);
  const RobotDef robot{st.g.r, 1.0};
  PlacementDef pd;
  pd.count = 30;
  pd.seed = 5;
  std::vector<Vec<2>> pos = place_robots<2>(pd, st.g.start, st.g.R, robot, *st.env);
  PlannerDef def;
  def.R = st.g.R;
  def.delta = std::max(st.g.r, 0.15 * st.g.R);
  Planner<2> central(def, robot, *st.env);
  central.set_heuristic(st.h.get());
  DecentralizedDef dd;
  dd.net.loss = loss;
  dd.net.dup = dup;
  dd.net.seed = 9;
  dd.max_attempts = attempts;
  dd.consensus = consensus;
  dd.echo_tree = echo_tree;
  DecentralizedPlanner<2> dec(def, robot, *st.env, dd);
  dec.set_heuristic(st.h.get());
  moved = cancelled = 0;
  for (int s = 0; s < 30; ++s) {
    SCOPED_TRACE(testing::Message() << "loss " << loss << " dup " << dup << " step " << s);
    const StepPlan<2> a = central.plan(pos);
    const StepPlan<2> b = dec.plan(pos);
    ASSERT_EQ(a.status, PlanStatus::Moved);
    if (b.status == PlanStatus::Cancelled) {
      EXPECT_TRUE(b.moves.empty());
      ++cancelled;
      continue;  // the same positions are planned again
    }
    ASSERT_EQ(b.status, PlanStatus::Moved);
    ASSERT_EQ(a.path, b.path);
    ASSERT_EQ(a.moves.size(), b.moves.size());
    for (std::size_t m = 0; m < a.moves.size(); ++m) ASSERT_EQ(a.moves[m].to, b.moves[m].to);
    ++moved;
    pos = apply(pos, a);
  }
}

TEST(Decentralized, LossAndDuplicationOnlyDelayOrCancel) {
  int moved = 0, cancelled = 0;
  expect_lossy_steps_safe(0.2, 0.1, 40, moved, cancelled);
  EXPECT_EQ(cancelled, 0);
  EXPECT_EQ(moved, 30);
  expect_lossy_steps_safe(0.5, 0.2, 2, moved, cancelled);
  EXPECT_GT(cancelled, 5);
  EXPECT_GT(moved + cancelled, 0);
}

// The echo flood's aggregation tree (the DDS agents'), with QUERY and CHECK before the token is
// back, decides what the DFS tree decides, on reliable networks of every latency kind and on
// lossy ones.
TEST(Decentralized, EchoTreeEqualsCentralized) {
  int compared = 0;
  random_configurations<2>(60 / kConfigDivisor, 31, 12, compared, Consensus::Tree, true);
  random_configurations<3>(16 / kConfigDivisor, 32, 12, compared, Consensus::Tree, true);
  EXPECT_GT(compared, 76 / kConfigDivisor * 6);
  int moved = 0, cancelled = 0;
  expect_lossy_steps_safe(0.2, 0.1, 40, moved, cancelled, Consensus::Tree, true);
  EXPECT_EQ(cancelled, 0);
  EXPECT_EQ(moved, 30);
}

// Its rounds cost two hops per level of a shallow tree instead of the DFS tree's: on 20 robots
// of thesis-dense at a constant 1 ms latency, the same 20 steps take fewer simulated ms (the
// critical path in hops), for 2 more messages per sensing edge.
TEST(Decentralized, EchoTreeShortensTheSimulatedStep) {
  Site<2>& st = site<2>("thesis-dense", 1);
  const RobotDef robot{st.g.r, 1.0};
  PlacementDef pd;
  pd.count = 20;
  pd.seed = 1;
  const std::vector<Vec<2>> start = place_robots<2>(pd, st.g.start, st.g.R, robot, *st.env);
  PlannerDef def;
  def.R = st.g.R;
  def.delta = std::max(st.g.r, 0.15 * st.g.R);
  double sim_ms[2] = {0, 0};
  std::uint64_t messages[2] = {0, 0};
  std::vector<std::vector<int>> paths[2];
  for (int e = 0; e < 2; ++e) {
    DecentralizedDef dd;
    dd.net.latency = parse_latency("const:1");
    dd.echo_tree = e == 1;
    DecentralizedPlanner<2> dec(def, robot, *st.env, dd);
    dec.set_heuristic(st.h.get());
    std::vector<Vec<2>> pos = start;
    for (int s = 0; s < 20; ++s) {
      const StepPlan<2> b = dec.plan(pos);
      ASSERT_EQ(b.status, PlanStatus::Moved);
      sim_ms[e] += b.net.converge_sim_ms;
      messages[e] += b.net.messages;
      paths[e].push_back(b.path);
      pos = apply(pos, b);
    }
  }
  EXPECT_EQ(paths[0], paths[1]);
  EXPECT_LT(sim_ms[1], 0.75 * sim_ms[0]);
  EXPECT_GT(messages[1], messages[0]);
}

// The thesis's flooding consensus (kept for reproduction) decides what the tree convergecast
// decides, on reliable networks of every latency kind and on lossy ones; it costs more
// messages in the frontier stages, and more the larger the team.
TEST(Decentralized, FloodingConsensusEqualsCentralized) {
  int compared = 0;
  random_configurations<2>(40 / kConfigDivisor, 21, 10, compared, Consensus::Flood);
  random_configurations<3>(12 / kConfigDivisor, 22, 10, compared, Consensus::Flood);
  EXPECT_GT(compared, 52 / kConfigDivisor * 5);
  int moved = 0, cancelled = 0;
  expect_lossy_steps_safe(0.2, 0.1, 40, moved, cancelled, Consensus::Flood);
  EXPECT_EQ(cancelled, 0);
  EXPECT_EQ(moved, 30);
}

TEST(Decentralized, FloodingConsensusCostsMoreMessagesAsTheTeamGrows) {
  Site<2>& st = site<2>("thesis-free", 1);
  const RobotDef robot{st.g.r, 1.0};
  PlannerDef def;
  def.R = st.g.R;
  def.delta = std::max(st.g.r, 0.15 * st.g.R);
  double per_robot[2][2] = {};  // [team 20, 80][tree, flood]: frontier-stage messages per robot
  const int teams[2] = {20, 80};
  for (int t = 0; t < 2; ++t) {
    PlacementDef pd;
    pd.count = teams[t];
    pd.seed = 3;
    const std::vector<Vec<2>> pos = place_robots<2>(pd, st.g.start, st.g.R, robot, *st.env);
    StepPlan<2> plans[2];
    for (int c = 0; c < 2; ++c) {
      DecentralizedDef dd;
      dd.consensus = c == 0 ? Consensus::Tree : Consensus::Flood;
      DecentralizedPlanner<2> dec(def, robot, *st.env, dd);
      dec.set_heuristic(st.h.get());
      plans[c] = dec.plan(pos);
      ASSERT_EQ(plans[c].status, PlanStatus::Moved);
      per_robot[t][c] = static_cast<double>(plans[c].net.by_stage[static_cast<int>(Stage::Frontier)]) / teams[t];
    }
    EXPECT_EQ(plans[0].path, plans[1].path);
    EXPECT_EQ(plans[0].key, plans[1].key);
    EXPECT_GT(per_robot[t][1], 2 * per_robot[t][0]) << "team " << teams[t];
  }
  // The convergecast costs the same per robot at any size; flooding grows with the diameter.
  EXPECT_LT(per_robot[1][0], 1.5 * per_robot[0][0]);
  EXPECT_GT(per_robot[1][1] / per_robot[1][0], per_robot[0][1] / per_robot[0][0]);
}

TEST(Decentralized, TotalLossCancelsEveryStep) {
  Site<2>& st = site<2>("thesis-free", 1);
  const RobotDef robot{st.g.r, 1.0};
  PlacementDef pd;
  pd.count = 12;
  pd.seed = 2;
  const std::vector<Vec<2>> pos = place_robots<2>(pd, st.g.start, st.g.R, robot, *st.env);
  PlannerDef def;
  def.R = st.g.R;
  def.delta = std::max(st.g.r, 0.15 * st.g.R);
  DecentralizedDef dd;
  dd.net.loss = 1.0;
  dd.max_attempts = 3;
  DecentralizedPlanner<2> dec(def, robot, *st.env, dd);
  dec.set_heuristic(st.h.get());
  for (int s = 0; s < 3; ++s) {
    const StepPlan<2> b = dec.plan(pos);
    EXPECT_EQ(b.status, PlanStatus::Cancelled);
    EXPECT_TRUE(b.moves.empty());
  }
}

// Thesis Alg. 3 takes the first DEPTH message to arrive as the parent, so the tree (and the path)
// would depend on latencies. Ours chooses parents once depths are final, by (heuristic, id): the
// same steps under five network seeds with widely spread latencies (uniform 0-5 ms), where the
// delivery order, and so the simulated convergence time, differs from seed to seed.
TEST(Decentralized, ParentTieBreakIgnoresArrivalOrder) {
  Site<2>& st = site<2>("thesis-dense", 2);
  const RobotDef robot{st.g.r, 1.0};
  PlacementDef pd;
  pd.count = 40;
  pd.seed = 3;
  const std::vector<Vec<2>> start = place_robots<2>(pd, st.g.start, st.g.R, robot, *st.env);
  PlannerDef def;
  def.R = st.g.R;
  def.delta = std::max(st.g.r, 0.15 * st.g.R);
  std::vector<std::vector<int>> paths_of_first;
  std::vector<double> converge;
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    DecentralizedDef dd;
    dd.net.latency = parse_latency("uniform:0:5");
    dd.net.seed = seed;
    DecentralizedPlanner<2> dec(def, robot, *st.env, dd);
    dec.set_heuristic(st.h.get());
    std::vector<Vec<2>> pos = start;
    std::vector<std::vector<int>> paths;
    double sim = 0;
    for (int s = 0; s < 15; ++s) {
      const StepPlan<2> b = dec.plan(pos);
      ASSERT_EQ(b.status, PlanStatus::Moved);
      paths.push_back(b.path);
      sim += b.net.converge_sim_ms;
      pos = apply(pos, b);
    }
    if (paths_of_first.empty()) paths_of_first = paths;
    EXPECT_EQ(paths, paths_of_first) << "network seed " << seed;
    converge.push_back(sim);
  }
  std::sort(converge.begin(), converge.end());
  EXPECT_LT(converge.front(), converge.back());  // the seeds really deliver differently
}

// The bridge pass (planner.cpp) in the decentralized form: motion components labelled by a
// least-id flood, counted by a convergecast, then the candidates again with the bridge's rules.
// The planner test's map: two motion-clear chains joined only by a sight line over a block.
TEST(Decentralized, BridgePassEqualsCentralized) {
  const World2 world = World2::create(Aabb2{{-50, -50}, {50, 1050}},
                                      {Polygon{{{-2, -5}, {2, -5}, {2, -0.5}, {-2, -0.5}}, {}}}, "test");
  WorldEnvironment<2> env(world, 1.0, 10.0);
  std::vector<Vec2> pos{{-4, 0}, {-10, 6}, {-10, 14.5}, {-10, 23}, {4, 0}, {10, 6}, {10, 14.5}, {10, 23}};
  auto h = make_euclidean<2>(Vec2(0, 1000));
  PlannerDef def;
  def.R = 10;
  def.delta = 1.5;
  Planner<2> central(def, RobotDef{}, env);
  central.set_heuristic(h.get());
  for (const char* latency : {"const:0", "uniform:0:5"}) {
    DecentralizedDef dd;
    dd.net.latency = parse_latency(latency);
    DecentralizedPlanner<2> dec(def, RobotDef{}, env, dd);
    dec.set_heuristic(h.get());
    const StepPlan<2> a = central.plan(pos);
    const StepPlan<2> b = dec.plan(pos);
    ASSERT_EQ(a.status, PlanStatus::Moved);
    ASSERT_TRUE(a.bridge);
    EXPECT_EQ(b.status, PlanStatus::Moved) << latency;
    EXPECT_TRUE(b.bridge) << latency;
    EXPECT_EQ(b.key, a.key);
    EXPECT_EQ(b.tail, a.tail);
    EXPECT_EQ(b.path, a.path);
    EXPECT_GT(b.net.by_stage[static_cast<std::size_t>(Stage::Tail)], 0u);
  }
}

// Batched candidate checks: one seeded mission stepped with both planners (same PlannerDef),
// equal decisions at every step the runtime finishes; returns the root's batch statistics of
// the steps that moved and counts the cancelled ones.
struct BatchedRun {
  std::vector<BatchStats> stats;
  int cancelled = 0;
  int retried = 0, retried_moved = 0;  // steps that needed the retry pass; of them, moved
  int passage_moved = 0;               // steps that moved on a passage candidate
  std::vector<CandidateKey> keys;      // each moved step's frontier key
};
BatchedRun batched_mission(const char* map, int robots, std::uint64_t seed, int steps, int max_candidates,
                           double loss, double dup, int retry_candidates = PlannerDef{}.retry_candidates,
                           bool passage = true, bool relay = false) {
  Site<2>& st = site<2>(map, 1);
  const RobotDef robot{st.g.r, 1.0};
  PlacementDef pd;
  pd.count = robots;
  pd.seed = seed;
  std::vector<Vec<2>> pos = place_robots<2>(pd, st.g.start, st.g.R, robot, *st.env);
  PlannerDef def;
  def.R = st.g.R;
  def.delta = std::max(st.g.r, 0.15 * st.g.R);
  def.max_candidates = max_candidates;
  def.retry_candidates = retry_candidates;
  def.passage_candidates = passage;
  def.passage_relay = relay;
  Planner<2> central(def, robot, *st.env);
  // The retry pass decides as one pass with the larger cap would (the kinds it skips were
  // searched to their end): a planner with that cap and no retry, fed the same positions.
  PlannerDef big = def;
  big.max_candidates = std::max(def.max_candidates, def.retry_candidates);
  big.retry_candidates = 0;
  Planner<2> single(big, robot, *st.env);
  single.set_heuristic(st.h.get());
  central.set_heuristic(st.h.get());
  DecentralizedDef dd;
  dd.net.loss = loss;
  dd.net.dup = dup;
  dd.net.seed = seed;
  DecentralizedPlanner<2> dec(def, robot, *st.env, dd);
  dec.set_heuristic(st.h.get());
  BatchedRun out;
  for (int s = 0; s < steps; ++s) {
    SCOPED_TRACE(testing::Message() << map << " N " << robots << " seed " << seed << " cap "
                                    << max_candidates << " loss " << loss << " step " << s);
    const StepPlan<2> a = central.plan(pos);
    const StepPlan<2> b = dec.plan(pos);
    const StepPlan<2> c = single.plan(pos);
    if (a.retried) {
      ++out.retried;
      out.retried_moved += a.status == PlanStatus::Moved;
      EXPECT_EQ(a.status, c.status);
      EXPECT_EQ(a.key, c.key);
      EXPECT_EQ(a.path, c.path);
    }
    if (b.status == PlanStatus::Cancelled) {
      EXPECT_TRUE(b.moves.empty());
      ++out.cancelled;
      continue;
    }
    EXPECT_EQ(a.status, b.status);
    if (a.status != PlanStatus::Moved || b.status != PlanStatus::Moved) break;
    EXPECT_EQ(a.key, b.key);
    EXPECT_EQ(a.tail, b.tail);
    EXPECT_EQ(a.path, b.path);
    if (a.key != b.key || a.path != b.path) break;
    out.stats.push_back(dec.batch_stats());
    EXPECT_EQ(dec.batch_stats().retried, a.retried);
    EXPECT_EQ(dec.batch_stats().passage, a.passage);
    EXPECT_EQ(b.kind, a.kind);
    out.passage_moved += a.kind == FrontierKind::Passage;
    out.keys.push_back(a.key);
    pos = apply(pos, a);
  }
  EXPECT_EQ(dec.sensor_out_of_range(), 0u);
  return out;
}

// Steps whose winner is not its batch's first candidate: the earlier ones in the batch were
// rejected by CHECK or failed the tail search, and the least feasible one won.
TEST(Decentralized, BatchWinnerNeedNotBeItsFirstCandidate) {
  const BatchedRun run = batched_mission("thesis-dense", 100, 1, 40, PlannerDef{}.max_candidates, 0, 0);
  EXPECT_EQ(run.cancelled, 0);
  int later_winner = 0, batches = 0;
  for (const BatchStats& s : run.stats) {
    EXPECT_GE(s.batches, 1);
    EXPECT_LE(s.largest, 32);
    EXPECT_GE(s.winner_index, 0);
    EXPECT_LT(s.winner_index, s.winner_batch_size);
    later_winner += s.winner_index > 0 && s.winner_batch_size > 1;
    batches += s.batches;
  }
  EXPECT_GT(later_winner, 0);
  EXPECT_GT(batches, static_cast<int>(run.stats.size()));  // some steps needed several batches
}

// A small candidate cap ends a kind in the middle of a batch: the candidates after the cap are
// never examined, whatever CHECK said of them, as in the centralized planner's try_kind.
TEST(Decentralized, CandidateCapCutsABatch) {
  // Two seeded missions where it happens (caps 1 and 2).
  for (const auto& [robots, seed, cap] : {std::tuple{40, 1, 1}, std::tuple{100, 2, 2}}) {
    const BatchedRun run = batched_mission("thesis-dense", robots, static_cast<std::uint64_t>(seed), 60, cap, 0, 0);
    EXPECT_EQ(run.cancelled, 0);
    EXPECT_EQ(run.stats.size(), 60u);
    int cut = 0;
    for (const BatchStats& s : run.stats) cut += s.cap_in_batch;
    EXPECT_GT(cut, 0);
  }
}

// Loss and duplication during batched rounds (multi-part CHECK DOWNs and QUERY UPs): no step
// is cancelled and every decision equals the centralized one.
TEST(Decentralized, LossDuringBatchedRounds) {
  const BatchedRun run = batched_mission("thesis-dense", 100, 1, 40, PlannerDef{}.max_candidates, 0.1, 0.05);
  EXPECT_EQ(run.cancelled, 0);
  int largest = 0;
  for (const BatchStats& s : run.stats) largest = std::max(largest, s.largest);
  EXPECT_GE(largest, 4);  // a CHECK of several messages (a 2D candidate fills most of one)
}

// The retry pass: with a cap of 1 tree search per kind, a step whose one search is
// push-blocked would be a fixed point; the retry (cap 48) finds its tail, and the agents decide
// the same (40 robots on `rooms`: the mission without retry stops at step 8).
TEST(Decentralized, RetryPassEqualsCentralized) {
  const BatchedRun run = batched_mission("rooms", 40, 1, 40, 1, 0, 0, 48);
  EXPECT_EQ(run.cancelled, 0);
  EXPECT_EQ(run.stats.size(), 40u);  // no fixed point: every step moved
  EXPECT_GT(run.retried_moved, 0);
  const BatchedRun none = batched_mission("rooms", 40, 1, 40, 1, 0, 0, 0, false);  // no passage pass either
  EXPECT_LT(none.stats.size(), 40u);
  EXPECT_EQ(none.retried, 0);
}

// The passage pass (README, "Passage") on the maze, whose 3-wide corridors stop every other
// kind: each agent proposes the points of its own geodesic descent path, and the team decides
// what the planner decides at every step; without the pass the team stops.
TEST(Decentralized, PassagePassEqualsCentralized) {
  int passage_moved = 0;
  for (const std::uint64_t seed : {4, 5}) {
    const BatchedRun run = batched_mission("maze", 35, seed, 40, PlannerDef{}.max_candidates, 0, 0);
    EXPECT_EQ(run.cancelled, 0);
    passage_moved += run.passage_moved;
    const BatchedRun none = batched_mission("maze", 35, seed, 40, PlannerDef{}.max_candidates, 0, 0,
                                            PlannerDef{}.retry_candidates, false);
    EXPECT_EQ(none.passage_moved, 0);
    EXPECT_LT(none.stats.size(), run.stats.size()) << seed;  // the pass moved where it stopped
  }
  EXPECT_GE(passage_moved, 2);
}

// planner.passage_relay: each end of a sensing edge the node touches witnesses its own sight
// to the node, so the team accepts exactly the planner's relayed candidates. On these maze
// placements the relayed team moves every one of the 60 steps, the plain pass stops earlier.
TEST(Decentralized, PassageRelayEqualsCentralized) {
  int passage_moved = 0;
  for (const std::uint64_t seed : {2, 3}) {
    const BatchedRun run = batched_mission("maze", 35, seed, 60, PlannerDef{}.max_candidates, 0, 0,
                                           PlannerDef{}.retry_candidates, true, true);
    EXPECT_EQ(run.cancelled, 0);
    passage_moved += run.passage_moved;
    const BatchedRun plain = batched_mission("maze", 35, seed, 60, PlannerDef{}.max_candidates, 0, 0,
                                             PlannerDef{}.retry_candidates, true, false);
    EXPECT_LT(plain.keys.size(), run.keys.size()) << seed;
  }
  EXPECT_GE(passage_moved, 4);
}

}  // namespace
}  // namespace ripsnav
