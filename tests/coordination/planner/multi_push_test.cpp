// Several pushes per step (issue 16 §2; README, "Several pushes per step").
#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <memory>
#include <string>
#include <tuple>

#include "coordination/mission/certificate.hpp"
#include "coordination/mission/placement.hpp"
#include "coordination/mission/world_env.hpp"
#include "coordination/planner/later_push.hpp"
#include "coordination/planner/planner.hpp"
#include "geometry/motion.hpp"
#include "maps/generators.hpp"
#include "topology/graph.hpp"

namespace ripsnav {
namespace {

// A generated world with a team placed at its start, planned with the geodesic heuristic.
template <int D>
struct Mission {
  Generated<D> g;
  WorldEnvironment<D> env;
  RobotDef robot;
  PlannerDef def;
  std::unique_ptr<GoalHeuristic<D>> h;
  std::vector<Vec<D>> pos;
  Mission(const char* map, std::uint64_t seed, int robots, std::uint64_t placement)
      : g(make_world(map, seed)), env(g.world, g.r, g.R), robot{g.r, 1.0} {
    PlacementDef pd;
    pd.count = robots;
    pd.seed = placement;
    pos = place_robots<D>(pd, g.start, g.R, robot, env);
    def.R = g.R;
    def.delta = std::max(g.r, 0.15 * g.R);
    h = make_geodesic<D>(env, g.goal, {}, g.r);
  }
  static Generated<D> make_world(const char* map, std::uint64_t seed) {
    if constexpr (D == 2) return generate2(GeneratorDef{map, seed, 1.0});
    else return generate3(GeneratorDef{map, seed, 1.0});
  }
  std::unique_ptr<Planner<D>> planner(int max_pushes) {
    PlannerDef d = def;
    d.max_pushes = max_pushes;
    auto p = std::make_unique<Planner<D>>(d, robot, env);
    p->set_heuristic(h.get());
    return p;
  }
  CertDef cert() const { return CertDef{def.R, g.r, robot.max_speed}; }
};

// Missions are shared between tests: the geodesic field of a 3D map takes seconds to build.
template <int D>
Mission<D>& mission(const char* map, std::uint64_t seed, int robots, std::uint64_t placement) {
  static std::map<std::tuple<std::string, std::uint64_t, int, std::uint64_t>, std::unique_ptr<Mission<D>>> cache;
  auto& slot = cache[{map, seed, robots, placement}];
  if (!slot) slot = std::make_unique<Mission<D>>(map, seed, robots, placement);
  return *slot;
}

template <int D>
void apply(std::vector<Vec<D>>& pos, std::span<const Move<D>> moves) {
  for (const auto& mv : moves) pos[static_cast<std::size_t>(mv.robot)] = mv.to;
}

// The moves of push k of a plan.
template <int D>
std::vector<Move<D>> moves_of(const StepPlan<D>& plan, int k) {
  std::vector<Move<D>> out;
  for (const auto& mv : plan.moves)
    if (mv.push == k) out.push_back(mv);
  return out;
}

// Push k's (tail..head) path, viewers, tail.
template <int D>
const std::vector<int>& path_of(const StepPlan<D>& p, int k) {
  return k == 0 ? p.path : p.later[static_cast<std::size_t>(k - 1)].path;
}
template <int D>
const std::vector<int>& viewers_of(const StepPlan<D>& p, int k) {
  return k == 0 ? p.viewers : p.later[static_cast<std::size_t>(k - 1)].viewers;
}

template <int D>
CsrGraph sensing_graph_of(Mission<D>& m, std::span<const Vec<D>> pos) {
  auto probe = m.planner(1);
  probe->plan(pos);
  return CsrGraph::from_edges(static_cast<int>(pos.size()), probe->sensing_edges());
}

// Requirement 1: every later push is what a fresh planner given C_{j-1} and the context decides;
// and the kept planner's next step equals a fresh planner's (its incremental state follows the
// pushes). Returns the number of later pushes seen.
template <int D>
int expect_pushes_equal_fresh(Mission<D>& m, int max_pushes, int steps, bool record) {
  auto kept = m.planner(max_pushes);
  std::vector<Vec<D>> pos = m.pos;
  int later = 0;
  for (int step = 0; step < steps; ++step) {
    SCOPED_TRACE(step);
    const StepPlan<D> plan = kept->plan(pos, record);
    const StepPlan<D> whole = m.planner(max_pushes)->plan(pos, record);
    EXPECT_EQ(plan.moves.size(), whole.moves.size());
    EXPECT_EQ(plan.later.size(), whole.later.size());
    EXPECT_EQ(plan.records.size(), whole.records.size());
    for (std::size_t k = 0; k < std::min(plan.moves.size(), whole.moves.size()); ++k) {
      EXPECT_EQ(plan.moves[k].robot, whole.moves[k].robot);
      EXPECT_EQ(plan.moves[k].to, whole.moves[k].to);
      EXPECT_EQ(plan.moves[k].push, whole.moves[k].push);
    }
    if (plan.status != PlanStatus::Moved) break;
    const std::vector<int> anchors = kept->anchors();
    EXPECT_EQ(anchors.size(), plan.later.size() + 1);
    LaterPushContext ctx;
    ctx.start(static_cast<int>(pos.size()), sensing_graph_of(m, std::span<const Vec<D>>(pos)));
    ctx.add(plan.path, plan.viewers, anchors[0]);
    std::vector<Vec<D>> cur = pos;
    apply<D>(cur, moves_of(plan, 0));
    for (std::size_t j = 1; j <= plan.later.size(); ++j) {
      const PushPlan<D>& want = plan.later[j - 1];
      auto fresh = m.planner(max_pushes);
      const StepPlan<D> got = fresh->plan_push(cur, ctx, record);
      EXPECT_EQ(got.status, PlanStatus::Moved);
      EXPECT_EQ(got.key, want.key);
      EXPECT_EQ(got.kind, want.kind);
      EXPECT_EQ(got.frontier, want.frontier);
      EXPECT_EQ(got.simplex, want.simplex);
      EXPECT_EQ(got.viewers, want.viewers);
      EXPECT_EQ(got.tail, want.tail);
      EXPECT_EQ(got.path, want.path);
      EXPECT_EQ(fresh->anchors(), std::vector<int>{anchors[j]});
      const auto mv = moves_of(plan, static_cast<int>(j));
      EXPECT_EQ(got.moves.size(), mv.size());
      for (std::size_t k = 0; k < std::min(got.moves.size(), mv.size()); ++k) {
        EXPECT_EQ(got.moves[k].robot, mv[k].robot);
        EXPECT_EQ(got.moves[k].from, mv[k].from);
        EXPECT_EQ(got.moves[k].to, mv[k].to);
        EXPECT_EQ(got.moves[k].push, static_cast<int>(j));
      }
      for (const auto& rec : got.records) {
        EXPECT_EQ(rec.push, static_cast<int>(j));
      }
      ctx.add(want.path, want.viewers, anchors[j]);
      apply<D>(cur, std::span<const Move<D>>(mv));
      ++later;
    }
    // Below the cap the pushes stopped because none qualified.
    if (max_pushes == 0 || push_count(plan) < max_pushes) {
      EXPECT_EQ(m.planner(max_pushes)->plan_push(cur, ctx).status, PlanStatus::FixedPoint);
    }
    pos = cur;
  }
  return later;
}

TEST(PlannerMultiPush, LaterPushesEqualAFreshPlannerOnTheirConfiguration2D) {
  EXPECT_GT(expect_pushes_equal_fresh<2>(mission<2>("thesis-sparse", 3, 60, 3), 0, 40, false), 80);
  EXPECT_GT(expect_pushes_equal_fresh<2>(mission<2>("thesis-dense", 2, 35, 2), 4, 30, true), 30);
}

TEST(PlannerMultiPush, LaterPushesEqualAFreshPlannerOnTheirConfiguration3D) {
  EXPECT_GT(expect_pushes_equal_fresh<3>(mission<3>("3d-window", 1, 30, 1), 0, 15, false), 30);
}

// A later push's cap counts tree searches per motion component of the unmoved robots
// (PlannerDef::later_cap_per_component). Within one candidate kind a per-push cap stops at `cap`
// trees in all, and until then no component has spent its own cap: the per-component planner
// searches the same candidates in the same order and finds the same winner. Where the per-push
// cap stopped a kind, it can find one there, before the next kind. So from the same C0 the two
// plans' pushes agree up to the first that differs, which is one the per-push planner did not
// find or one of an earlier kind than the per-push planner's. A small cap makes that common.
template <int D>
void expect_component_caps_extend(Mission<D>& m, int cap, int steps, int min_differ) {
  PlannerDef per_push = m.def, per_comp = m.def;
  per_push.max_pushes = per_comp.max_pushes = 0;
  per_push.max_candidates = per_comp.max_candidates = cap;
  per_push.later_cap_per_component = false;
  per_comp.later_cap_per_component = true;
  Planner<D> a(per_push, m.robot, m.env), b(per_comp, m.robot, m.env);
  a.set_heuristic(m.h.get());
  b.set_heuristic(m.h.get());
  const auto kind_of = [](const StepPlan<D>& p, int k) {
    return k == 0 ? p.kind : p.later[static_cast<std::size_t>(k - 1)].kind;
  };
  std::vector<Vec<D>> pos = m.pos;
  int differ = 0, more = 0, pushes_a = 0, pushes_b = 0;
  for (int step = 0; step < steps; ++step) {
    SCOPED_TRACE(step);
    const StepPlan<D> pa = a.plan(pos), pb = b.plan(pos);
    ASSERT_EQ(pa.status, pb.status);
    if (pb.status != PlanStatus::Moved) break;
    int k = 0;
    while (k < push_count(pa) && k < push_count(pb) && path_of(pa, k) == path_of(pb, k) &&
           kind_of(pa, k) == kind_of(pb, k))
      ++k;
    ASSERT_GT(k, 0) << "the first push has one cap";
    if (k < push_count(pb)) {
      ++differ;
      if (k < push_count(pa)) {
        EXPECT_LT(kind_of(pb, k), kind_of(pa, k)) << "push " << k;
      }
    } else {
      EXPECT_EQ(k, push_count(pa)) << "the per-component planner stopped first";
    }
    more += push_count(pb) > push_count(pa);
    pushes_a += push_count(pa);
    pushes_b += push_count(pb);
    apply<D>(pos, pb.moves);
  }
  EXPECT_GE(differ, min_differ) << pushes_a << " against " << pushes_b << " pushes";
  EXPECT_GT(more, 0);
}

TEST(PlannerMultiPush, ComponentCapsExtendThePerPushCap2D) {
  expect_component_caps_extend<2>(mission<2>("thesis-sparse", 3, 60, 3), 1, 30, 8);
}

TEST(PlannerMultiPush, ComponentCapsExtendThePerPushCap3D) {
  expect_component_caps_extend<3>(mission<3>("3d-window", 1, 30, 1), 1, 12, 3);
}

// With the per-component cap (a cap of one tree, so that it binds), every later push is still
// what a fresh planner decides on its configuration, recorded or not, and a recorded plan (the
// sequential search of explain) makes the same pushes as the batched one.
TEST(PlannerMultiPush, ComponentCapPushesEqualAFreshPlannerAndTheRecordedPlan2D) {
  Mission<2>& m = mission<2>("thesis-sparse", 3, 60, 5);
  m.def.later_cap_per_component = true;
  m.def.max_candidates = 1;
  EXPECT_GT(expect_pushes_equal_fresh<2>(m, 0, 25, false), 50);
  EXPECT_GT(expect_pushes_equal_fresh<2>(m, 0, 10, true), 20);
  auto quiet = m.planner(0), recorded = m.planner(0);
  std::vector<Vec2> pos = m.pos;
  for (int step = 0; step < 25; ++step) {
    SCOPED_TRACE(step);
    const StepPlan<2> a = quiet->plan(pos), b = recorded->plan(pos, true);
    ASSERT_EQ(a.moves.size(), b.moves.size());
    for (std::size_t k = 0; k < a.moves.size(); ++k) {
      EXPECT_EQ(a.moves[k].robot, b.moves[k].robot);
      EXPECT_EQ(a.moves[k].to, b.moves[k].to);
      EXPECT_EQ(a.moves[k].push, b.moves[k].push);
    }
    if (a.status != PlanStatus::Moved) break;
    apply<2>(pos, a.moves);
  }
}

// Requirement 2: the step's pushes, one after another, are a clean sequential schedule; every
// intermediate configuration C_j and the step's end are connected.
template <int D>
int expect_certified(Mission<D>& m, int steps) {
  auto planner = m.planner(0);
  Certifier<D> cert(m.g.world, m.cert());
  std::vector<Vec<D>> pos = m.pos;
  int later = 0;
  for (int step = 1; step <= steps; ++step) {
    SCOPED_TRACE(step);
    StepPlan<D> plan = planner->plan(pos);
    if (plan.status != PlanStatus::Moved) break;
    double t = 0;
    for (Move<D>& mv : plan.moves) {
      mv.t_start = t;
      mv.t_end = move_end_time<D>(mv.from, mv.to, m.robot.max_speed, t);
      t = mv.t_end;
    }
    std::vector<Vec<D>> after = pos;
    apply<D>(after, plan.moves);
    const CertificateResult r = cert.step(step, pos, plan.moves, after);
    EXPECT_TRUE(r.ok()) << to_string(r.violation.kind) << ": " << r.violation.detail;
    std::vector<Vec<D>> cur = pos;
    for (int j = 0; j < push_count(plan); ++j) {
      apply<D>(cur, moves_of(plan, j));
      const CertificateResult c = cert.configuration(step, cur);
      EXPECT_TRUE(c.ok()) << "after push " << j << ": " << c.violation.detail;
    }
    EXPECT_EQ(cur, after);
    later += push_count(plan) - 1;
    pos = after;
  }
  return later;
}

TEST(PlannerMultiPush, ReplayedPushesAreCertified2D) {
  for (const std::uint64_t seed : {1, 4})
    EXPECT_GT(expect_certified<2>(mission<2>("thesis-dense", seed, 40, seed), 60), 60);
  EXPECT_GT(expect_certified<2>(mission<2>("thesis-sparse", 2, 80, 5), 60), 150);
}

TEST(PlannerMultiPush, ReplayedPushesAreCertified3D) {
  EXPECT_GT(expect_certified<3>(mission<3>("3d-window", 2, 30, 2), 30), 60);
}

// Requirements 4 and 5: max_pushes = 1 plans no later push and is push 0 of any other cap; a
// cap N gives the first N pushes of the uncapped plan; no robot moves twice; later paths and
// viewers are unmoved robots; later tails are adjacent to no other tail in C0, are no earlier
// viewer or anchor, and their link in C0 is non-empty and connected (checked here directly).
bool link_connected_here(const CsrGraph& g, int t) {
  const auto nb = g.neighbors(t);
  if (nb.empty()) return false;
  std::vector<int> comp(nb.begin(), nb.end()), seen{nb[0]};
  for (std::size_t q = 0; q < seen.size(); ++q)
    for (const int w : g.neighbors(seen[q]))
      if (std::count(comp.begin(), comp.end(), w) && !std::count(seen.begin(), seen.end(), w))
        seen.push_back(w);
  return seen.size() == nb.size();
}

template <int D>
void expect_later_rules(Mission<D>& m, int steps) {
  auto one = m.planner(1), two = m.planner(2), three = m.planner(3), any = m.planner(0);
  std::vector<Vec<D>> pos = m.pos;
  int capped = 0;
  for (int step = 0; step < steps; ++step) {
    SCOPED_TRACE(step);
    const StepPlan<D> p1 = one->plan(pos), p3 = three->plan(pos), p = any->plan(pos);
    const StepPlan<D> p2 = two->plan(pos);
    if (p.status != PlanStatus::Moved) break;
    EXPECT_TRUE(p1.later.empty());
    EXPECT_EQ(push_count(p1), 1);
    EXPECT_LE(push_count(p2), 2);
    EXPECT_LE(push_count(p3), 3);
    capped += push_count(p3) == 3;
    for (const StepPlan<D>* q : {&p1, &p2, &p3}) {
      ASSERT_LE(push_count(*q), push_count(p));
      EXPECT_EQ(push_count(*q), std::min(push_count(p), q == &p1 ? 1 : q == &p2 ? 2 : 3));
      for (int k = 0; k < push_count(*q); ++k) EXPECT_EQ(path_of(*q, k), path_of(p, k));
      ASSERT_LE(q->moves.size(), p.moves.size());
      for (std::size_t k = 0; k < q->moves.size(); ++k) EXPECT_EQ(q->moves[k].to, p.moves[k].to);
    }
    const CsrGraph g0 = sensing_graph_of(m, std::span<const Vec<D>>(pos));
    std::vector<int> moved(pos.size(), 0), tails, no_tail;
    for (const auto& mv : p.moves) EXPECT_EQ(moved[static_cast<std::size_t>(mv.robot)]++, 0);
    std::fill(moved.begin(), moved.end(), 0);
    for (int k = 0; k < push_count(p); ++k) {
      const int tail = path_of(p, k).front();
      if (k > 0) {
        for (const int v : path_of(p, k)) EXPECT_EQ(moved[static_cast<std::size_t>(v)], 0);
        for (const int v : viewers_of(p, k)) EXPECT_EQ(moved[static_cast<std::size_t>(v)], 0);
        for (const int t : tails) {
          const auto nb = g0.neighbors(t);
          EXPECT_FALSE(std::binary_search(nb.begin(), nb.end(), tail));
        }
        EXPECT_EQ(std::count(no_tail.begin(), no_tail.end(), tail), 0);
        EXPECT_TRUE(link_connected_here(g0, tail));
      }
      for (const int v : path_of(p, k)) moved[static_cast<std::size_t>(v)] = 1;
      tails.push_back(tail);
      no_tail.insert(no_tail.end(), viewers_of(p, k).begin(), viewers_of(p, k).end());
      if (any->anchors()[static_cast<std::size_t>(k)] >= 0)
        no_tail.push_back(any->anchors()[static_cast<std::size_t>(k)]);
    }
    apply<D>(pos, p.moves);
  }
  EXPECT_GT(capped, 10);
}

TEST(PlannerMultiPush, CapsAndLaterRules2D) {
  expect_later_rules<2>(mission<2>("thesis-dense", 1, 35, 1), 40);
}

TEST(PlannerMultiPush, CapsAndLaterRules3D) {
  expect_later_rules<3>(mission<3>("3d-window", 2, 30, 2), 25);
}

// Requirement 3: two strands L0..L3 and R0..R3 around a box, joined at the front by F and at the
// back by S, which sees L0 and R0 along lines that pass 0.71 < r from two small boxes: sensing
// edges a body cannot travel, so S is its own motion component and no tree reaches it. L0 and
// R0 are each non-cut, but removing both isolates S. Push 0 takes R0 (the deepest leaf); the
// second push's only possible leaf is L0, whose C0 link {L1, S} is not connected: it is refused,
// and the step has one push.
TEST(PlannerMultiPush, TwoTailsThatSeparateTheBandTogetherAreRefusedAsAPair) {
  const World2 world = World2::create(
      Aabb2{{-50, -50}, {50, 150}},
      {Polygon{{{-3, 2}, {3, 2}, {3, 22}, {-3, 22}}, {}},
       Polygon{{{-5, -5}, {-3.5, -5}, {-3.5, -3.5}, {-5, -3.5}}, {}},
       Polygon{{{3.5, -5}, {5, -5}, {5, -3.5}, {3.5, -3.5}}, {}}},
      "ring");
  WorldEnvironment<2> env(world, 1.0, 10.0);
  const std::vector<Vec2> pos{{-6, 0}, {-6, 8}, {-6, 16}, {-6, 24}, {0, 30},  // L0..L3, F
                              {6, 24}, {6, 16}, {6, 8},   {6, 0},   {0, -6}};  // R3..R0, S
  const int L0 = 0, R0 = 8, S = 9;
  auto h = make_euclidean<2>(Vec2(0, 100));
  PlannerDef def;
  def.R = 10;
  def.delta = 1.5;
  def.max_pushes = 0;
  Planner<2> planner(def, RobotDef{}, env);
  planner.set_heuristic(h.get());
  const StepPlan<2> plan = planner.plan(pos);
  // The ring's facts: a cycle in the sensing graph, S outside every motion-clear tree.
  PlannerDef one = def;
  one.max_pushes = 1;
  Planner<2> probe(one, RobotDef{}, env);
  probe.set_heuristic(h.get());
  const StepPlan<2> single = probe.plan(pos);
  const CsrGraph g0 = CsrGraph::from_edges(10, probe.sensing_edges());
  ASSERT_EQ(probe.sensing_edges().size(), 10u);
  EXPECT_EQ(single.motion_components, 2);
  std::vector<std::uint8_t> cut;
  articulation_points(g0, cut);
  EXPECT_EQ(cut, std::vector<std::uint8_t>(10, 0));
  std::vector<std::array<int, 2>> without;
  for (const auto& e : probe.sensing_edges())
    if (e[0] != L0 && e[1] != L0 && e[0] != R0 && e[1] != R0) without.push_back(e);
  EXPECT_TRUE(CsrGraph::from_edges(10, without).neighbors(S).empty());

  ASSERT_EQ(plan.status, PlanStatus::Moved);
  EXPECT_EQ(plan.tail, R0);
  EXPECT_EQ(plan.path, (std::vector<int>{8, 7, 6, 5, 4}));
  EXPECT_TRUE(plan.later.empty());
  // The pair is refused: L0's link in C0 is not connected.
  std::vector<std::uint8_t> seen;
  std::vector<int> queue;
  EXPECT_FALSE(planner_detail::link_connected(g0, L0, seen, queue));
  std::vector<Vec2> after = pos;
  apply<2>(after, plan.moves);
  EXPECT_TRUE(certify_configuration<2>(world, CertDef{10, 1, 1}, 1, after).ok());
}

// The context's bookkeeping, by hand: links follow places, tails mark their C0 neighbours.
TEST(PlannerMultiPush, ContextLinksFollowPlaces) {
  // g0: a path 0-1-2-3-4-5-6 plus 1-5.
  const CsrGraph g0 = CsrGraph::from_edges(
      7, std::vector<std::array<int, 2>>{{0, 1}, {1, 2}, {2, 3}, {3, 4}, {4, 5}, {5, 6}, {1, 5}});
  LaterPushContext ctx;
  ctx.start(7, g0);
  // Push 0: path 3 -> 2 -> 1 (head 1), viewers {1, 5}: 2 takes the head's place.
  ctx.add(std::vector<int>{3, 2, 1}, std::vector<int>{1, 5}, -1);
  EXPECT_EQ(ctx.push, 1);
  EXPECT_EQ(ctx.links, (std::vector<int>{2, 5}));
  EXPECT_EQ(ctx.heads, (std::vector<int>{1}));
  EXPECT_EQ(ctx.node_of, (std::vector<int>{-1, 0, -1, -1, -1, -1, -1}));
  EXPECT_EQ(ctx.moved, (std::vector<std::uint8_t>{0, 1, 1, 1, 0, 0, 0}));
  EXPECT_EQ(ctx.linked, (std::vector<std::uint8_t>{0, 1, 0, 0, 0, 1, 0}));
  EXPECT_EQ(ctx.near_tail, (std::vector<std::uint8_t>{0, 0, 1, 1, 1, 0, 0}));
  // Push 1: path 6 -> 5 moves 5, a link of node 0, to node 1: 6 takes its place for both
  // nodes. Push 2: robot 0 alone, anchored by 4; its own place is vacated.
  ctx.add(std::vector<int>{6, 5}, std::vector<int>{5}, -1);
  EXPECT_EQ(ctx.links, (std::vector<int>{2, 6, 6}));
  ctx.add(std::vector<int>{0}, std::vector<int>{0}, 4);
  EXPECT_EQ(ctx.links, (std::vector<int>{2, 6, 6, 4}));
  EXPECT_EQ(ctx.link_start, (std::vector<int>{0, 2, 3, 4}));
  EXPECT_EQ(ctx.tails, (std::vector<int>{3, 6, 0}));
  EXPECT_EQ(ctx.heads, (std::vector<int>{1, 5, 0}));
  EXPECT_EQ(ctx.push, 3);
  // Counted edges at C_3: none at robots 1, 5 and 0 (on nodes) but their links.
  const std::vector<std::array<int, 2>> sensing{{0, 1}, {1, 2}, {1, 6}, {2, 3}, {2, 6}, {4, 5}, {4, 6}};
  std::vector<std::array<int, 2>> counted;
  planner_detail::counted_sensing_edges(sensing, ctx, counted);
  EXPECT_EQ(counted, (std::vector<std::array<int, 2>>{
                         {2, 3}, {2, 6}, {4, 6}, {1, 2}, {1, 6}, {5, 6}, {0, 4}}));
}

TEST(PlannerMultiPush, LinkConnectedOnSmallGraphs) {
  std::vector<std::uint8_t> seen;
  std::vector<int> queue;
  // A wheel: hub 0, rim 1-2-3-4-1. The hub's link is the rim (a cycle), a rim vertex's link is
  // the hub and its two rim neighbours (a path through the hub).
  const CsrGraph wheel = CsrGraph::from_edges(5, std::vector<std::array<int, 2>>{
      {0, 1}, {0, 2}, {0, 3}, {0, 4}, {1, 2}, {2, 3}, {3, 4}, {1, 4}});
  EXPECT_TRUE(planner_detail::link_connected(wheel, 0, seen, queue));
  EXPECT_TRUE(planner_detail::link_connected(wheel, 1, seen, queue));
  // A 4-cycle: each vertex's two neighbours are not adjacent.
  const CsrGraph cycle = CsrGraph::from_edges(4, std::vector<std::array<int, 2>>{
      {0, 1}, {1, 2}, {2, 3}, {0, 3}});
  for (int v = 0; v < 4; ++v) EXPECT_FALSE(planner_detail::link_connected(cycle, v, seen, queue));
  // A path's end has one neighbour (connected); an isolated vertex has an empty link.
  const CsrGraph path = CsrGraph::from_edges(4, std::vector<std::array<int, 2>>{{0, 1}, {1, 2}});
  EXPECT_TRUE(planner_detail::link_connected(path, 0, seen, queue));
  EXPECT_FALSE(planner_detail::link_connected(path, 1, seen, queue));
  EXPECT_FALSE(planner_detail::link_connected(path, 3, seen, queue));
}

}  // namespace
}  // namespace ripsnav
