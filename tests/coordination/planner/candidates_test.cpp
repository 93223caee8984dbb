#include "coordination/planner/candidates.hpp"

#include <gtest/gtest.h>

#include <algorithm>

#include "coordination/planner/feasibility.hpp"
#include "geometry/rng.hpp"
#include "tests/coordination/test_env.hpp"

namespace ripsnav::planner_detail {
namespace {

using Lists = std::vector<std::vector<DegenerateFrontierCandidate<2>>>;

// Per-robot sorted lists with many equal doubles (a lattice), so the merge must break ties on
// the rest of the key as the sort does.
Lists random_lists(std::uint64_t seed, int robots) {
  Rng rng(seed);
  Lists lists(static_cast<std::size_t>(robots));
  for (int v = 0; v < robots; ++v) {
    auto& l = lists[static_cast<std::size_t>(v)];
    const int count = static_cast<int>(rng.below(12));  // some lists empty
    for (int s = 0; s < count; ++s) {
      DegenerateFrontierCandidate<2> dc;
      dc.key.key = static_cast<double>(rng.below(6));
      dc.key.kind = 2;
      dc.key.simplex = {v, -1, -1};
      dc.key.sample = static_cast<int>(rng.below(400));
      dc.p = Vec<2>(v, s);
      l.push_back(dc);
    }
    std::sort(l.begin(), l.end(), [](const auto& a, const auto& b) { return a.key < b.key; });
    // Equal keys cannot be ordered by the stream; the generator keeps the key total.
    const auto same = [](const auto& a, const auto& b) { return a.key == b.key; };
    l.erase(std::unique(l.begin(), l.end(), same), l.end());
  }
  return lists;
}

// The keys the stream gives; each candidate must be the entry last_list()/last_index() name.
std::vector<CandidateKey> drain(CandidateStream<2> s, const Lists& lists) {
  std::vector<CandidateKey> out;
  for (Candidate<2> c; s.next(c);) {
    const auto& l = lists[static_cast<std::size_t>(s.last_list())];
    const auto& dc = l[static_cast<std::size_t>(s.last_index())];
    EXPECT_EQ(dc.key, c.key);
    EXPECT_EQ(dc.p, c.p);
    EXPECT_EQ(c.kind, FrontierKind::Degenerate0);
    out.push_back(c.key);
  }
  return out;
}

TEST(PlannerCandidateStream, MergeEqualsSortedConcatenation) {
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    SCOPED_TRACE(seed);
    const Lists lists = random_lists(seed, 30);
    std::vector<CandidateKey> all;
    for (const auto& l : lists)
      for (const auto& dc : l) all.push_back(dc.key);
    std::sort(all.begin(), all.end());
    const CandidateStream<2> s(lists, FrontierKind::Degenerate0);
    EXPECT_TRUE(s.merged());
    EXPECT_EQ(drain(s, lists), all);
  }
}

TEST(PlannerCandidateStream, SortedListIsStreamedAsIs) {
  std::vector<Candidate<2>> list(3);
  for (int k = 0; k < 3; ++k) list[static_cast<std::size_t>(k)].key.key = k;
  CandidateStream<2> s(list);
  EXPECT_FALSE(s.merged());
  Candidate<2> c;
  for (int k = 0; k < 3; ++k) {
    ASSERT_TRUE(s.next(c));
    EXPECT_EQ(c.key.key, k);
  }
  EXPECT_FALSE(s.next(c));
}

// Known-blocked entries (an obstacle, or a body unmoved since the verdict) are passed over and
// counted; a body that moved since, or a sensing edge, keeps its entry in the stream.
// Ordered on demand: the stream gives exactly the fully sorted sequence, through several blocks,
// and a second stream over the same (now partly ordered) list gives it again.
TEST(PlannerCandidateStream, OrderedOnDemandEqualsFullSort) {
  Rng rng(17);
  OrderedOnDemand<2> list;
  for (int i = 0; i < 1000; ++i) {
    Candidate<2> c;
    c.key.key = static_cast<double>(rng.below(20));  // many equal doubles
    c.key.simplex = {i, -1, -1};
    c.kind = FrontierKind::Fence;
    c.p = Vec<2>(i, 0);
    list.items.push_back(c);
  }
  const std::vector<Candidate<2>> unordered = list.items;
  std::vector<Candidate<2>> ref = list.items;
  std::sort(ref.begin(), ref.end(), [](const auto& a, const auto& b) { return a.key < b.key; });
  for (int pass = 0; pass < 2; ++pass) {
    CandidateStream<2> s(list);
    std::vector<int> got;
    for (Candidate<2> c; s.next(c);) got.push_back(c.key.simplex[0]);
    ASSERT_EQ(got.size(), ref.size());
    for (std::size_t i = 0; i < ref.size(); ++i) ASSERT_EQ(got[i], ref[i].key.simplex[0]) << pass << " " << i;
  }
  // A stream that stops early orders only a prefix.
  list.items = unordered;
  list.sorted = 0;
  CandidateStream<2> s(list);
  Candidate<2> c;
  for (int i = 0; i < 10; ++i) ASSERT_TRUE(s.next(c));
  EXPECT_LT(list.sorted, list.items.size());
  EXPECT_EQ(c.key.simplex[0], ref[9].key.simplex[0]);
}

TEST(PlannerCandidateStream, SkipsKnownBlockedEntries) {
  const Lists lists = random_lists(7, 30);
  Feasibility<2> kept;
  kept.note_moves(std::vector<std::uint8_t>(30, 1), false);  // plan 1: everyone placed
  kept.forget_all(lists.size());
  for (std::size_t v = 0; v < lists.size(); ++v) kept.forget(v, lists[v].size());
  kept.note_moves(std::vector<std::uint8_t>(30, 0), true);  // plan 2: nobody moved
  std::vector<std::uint8_t> moved(30, 0);
  moved[5] = 1;
  // The sensing graph of plan 3: edges 1-2 and 5-6; 1-3 is none (any more).
  const std::vector<std::array<int, 2>> edges{{1, 2}, {5, 6}};
  const CsrGraph sensing = CsrGraph::from_edges(30, edges);
  const std::vector<Vec2> pos(30, Vec2::Zero());
  Rng rng(99);
  std::vector<CandidateKey> open;
  int blocked = 0;
  for (std::size_t v = 0; v < lists.size(); ++v) {
    for (std::size_t i = 0; i < lists[v].size(); ++i) {
      Blocked& b = kept.deg_blocked[v][i];
      const auto pick = rng.below(7);
      if (pick == 0) b = {Reject::Obstacle, -1, -1, 2};
      if (pick == 1) b = {Reject::BodyOverlap, 4, -1, 2};      // robot 4 never moves
      if (pick == 2) b = {Reject::CutsSensingEdge, 1, 2, 2};   // still an edge, ends unmoved
      if (pick == 3) b = {Reject::BodyOverlap, 5, -1, 2};      // robot 5 moves in plan 3
      if (pick == 4) b = {Reject::CutsSensingEdge, 1, 3, 2};   // no edge any more
      if (pick == 5) b = {Reject::CutsSensingEdge, 5, 6, 2};   // an end moved
      if (pick <= 2) ++blocked;
      else open.push_back(lists[v][i].key);
    }
  }
  kept.note_moves(moved, true);  // plan 3: robot 5 moved
  kept.index_sensing(pos, sensing, 0.5, 10);
  std::sort(open.begin(), open.end());
  CandidateStream<2> s(lists, FrontierKind::Degenerate0, &kept);
  std::vector<CandidateKey> got;
  for (Candidate<2> c; s.next(c);) {
    EXPECT_FALSE(kept.known_rejected(s.last_list(), s.last_index()));
    got.push_back(c.key);
  }
  EXPECT_EQ(got, open);
  EXPECT_EQ(s.skipped(), blocked);
  EXPECT_GT(blocked, 0);
  // Without a verdict table nothing is skipped.
  EXPECT_EQ(drain(CandidateStream<2>(lists, FrontierKind::Degenerate0), lists).size(),
            open.size() + static_cast<std::size_t>(blocked));
}

}  // namespace
}  // namespace ripsnav::planner_detail

namespace ripsnav::planner_detail {
namespace {

// The edge degenerate candidates (3D) kept across calls equal those of a fresh Candidates on the
// same positions and moved flags: seeded random teams where some robots move between calls
// (a step) and some are flagged as moved (a later push), both rings and both ways.
TEST(PlannerCandidates, KeptEdgeCandidatesEqualFreshOnes) {
  PlannerDef def;
  def.degenerate_both_ways = true;
  def.degenerate_short_ring = true;
  const RobotDef robot{0.5, 1.0};
  test::FreeBox<3> env{100, 0.5};
  const auto h = make_euclidean<3>(Vec3(60, 10, -20));
  Rng rng(5);
  std::vector<Vec3> pos(60);
  for (Vec3& p : pos) p = Vec3(rng.uniform(-12, 12), rng.uniform(-12, 12), rng.uniform(-12, 12));
  Candidates<3> kept_c;
  Feasibility<3> kept_f;
  int compared = 0;
  for (int round = 0; round < 6; ++round) {
    std::vector<std::uint8_t> moved;
    if (round % 2 == 1) {  // a later push: some flagged, positions as they are
      moved.assign(pos.size(), 0);
      for (std::size_t v = 0; v < pos.size(); v += 3 + static_cast<std::size_t>(round)) moved[v] = 1;
    } else if (round > 0) {  // a step: a few robots move
      for (std::size_t v = 0; v < pos.size(); v += 7) pos[v] += Vec3(rng.uniform(-2, 2), 1, 0);
    }
    EdgeFacts<3> facts;
    facts.cx = RipsComplex<3>::build(pos, def.R);
    const StepView<3> s{def, robot, env, *h, pos};
    CandidateStream<3> sa = kept_c.degenerate_candidates(s, facts, 1, kept_f, false, moved);
    Candidates<3> fresh_c;
    Feasibility<3> fresh_f;
    CandidateStream<3> sb = fresh_c.degenerate_candidates(s, facts, 1, fresh_f, false, moved);
    const auto& a = kept_c.edge_found;
    const auto& b = fresh_c.edge_found;
    ASSERT_EQ(a.size(), b.size()) << round;
    ASSERT_EQ(kept_f.edge_blocked.size(), a.size());  // a verdict slot per kept candidate
    for (std::size_t i = 0; i < a.size(); ++i) {
      ASSERT_EQ(a[i].key <=> b[i].key, std::weak_ordering::equivalent) << round << " " << i;
      ASSERT_EQ(a[i].p, b[i].p);
    }
    compared += static_cast<int>(a.size());
    Candidate<3> ca, cb;
    std::size_t streamed = 0;
    while (sa.next(ca)) {
      ASSERT_TRUE(sb.next(cb));
      ASSERT_TRUE(sa.flat());
      ASSERT_EQ(static_cast<std::size_t>(sa.last_index()), streamed++);
      ASSERT_EQ(ca.key <=> cb.key, std::weak_ordering::equivalent);
      ASSERT_EQ(ca.p, cb.p);
      ASSERT_EQ(ca.kind, FrontierKind::Degenerate1);
    }
    EXPECT_FALSE(sb.next(cb));
    EXPECT_EQ(streamed, a.size());
  }
  EXPECT_GT(compared, 1000);
}

// The kept verdicts of edge candidates (3D), carried through the candidates' updates across
// steps (robots move) and later pushes (robots flagged), give the Reject a fresh feasible() gives
// on the same positions, for every candidate; those the stream passes over are rejected afresh
// for the same reason. A cramped box, so that obstacles, bodies and sensing edges all block.
// Kept vertex candidates equal a fresh Candidates' on the same positions: rounds of pushes that
// move robots onto their parents' places (lists taken over, ids renamed), a head onto a new
// place, robots flagged as moved (a later push), both rings and both ways.
TEST(PlannerCandidates, KeptVertexCandidatesEqualFreshOnes) {
  PlannerDef def;
  def.degenerate_both_ways = true;
  def.degenerate_short_ring = true;
  const RobotDef robot{0.5, 1.0};
  test::FreeBox<2> env{100, 0.5};
  const auto h = make_euclidean<2>(Vec2(60, 10));
  Rng rng(23);
  std::vector<Vec2> pos(80);
  for (Vec2& p : pos) p = Vec2(rng.uniform(-20, 20), rng.uniform(-20, 20));
  Candidates<2> kept_c;
  Feasibility<2> kept_f;
  int taken_over = 0;
  for (int round = 0; round < 8; ++round) {
    std::vector<std::uint8_t> moved;
    if (round % 3 == 2) {  // a later push: some flagged, positions as they are
      moved.assign(pos.size(), 0);
      for (std::size_t v = 0; v < pos.size(); v += 3) moved[v] = 1;
    } else if (round > 0) {  // a push along a random path: each robot onto the next one's place
      std::vector<int> path;
      for (int k = 0; k < 12; ++k) path.push_back(static_cast<int>(rng.below(pos.size())));
      std::sort(path.begin(), path.end());
      path.erase(std::unique(path.begin(), path.end()), path.end());
      for (std::size_t k = 0; k + 1 < path.size(); ++k)
        pos[static_cast<std::size_t>(path[k])] = pos[static_cast<std::size_t>(path[k + 1])];
      pos[static_cast<std::size_t>(path.back())] = Vec2(rng.uniform(-20, 20), rng.uniform(-20, 20));
      taken_over += static_cast<int>(path.size()) - 1;
    }
    EdgeFacts<2> facts;
    const StepView<2> s{def, robot, env, *h, pos};
    kept_c.degenerate_candidates(s, facts, 0, kept_f, false, moved);
    Candidates<2> fresh_c;
    Feasibility<2> fresh_f;
    fresh_c.degenerate_candidates(s, facts, 0, fresh_f, false, moved);
    for (std::size_t v = 0; v < pos.size(); ++v) {
      if (!moved.empty() && moved[v]) continue;  // not streamed in a later push
      const auto& a = kept_c.deg_cache[v];
      const auto& b = fresh_c.deg_cache[v];
      ASSERT_EQ(a.size(), b.size()) << round << " " << v;
      ASSERT_EQ(kept_f.deg_blocked[v].size(), a.size());
      for (std::size_t i = 0; i < a.size(); ++i) {
        ASSERT_EQ(a[i].key, b[i].key) << round << " " << v << " " << i;
        ASSERT_EQ(a[i].key.key, b[i].key.key);
        ASSERT_EQ(a[i].p, b[i].p);
      }
    }
  }
  EXPECT_GT(taken_over, 20);
}

TEST(PlannerCandidates, KeptEdgeVerdictsEqualFreshOnes) {
  PlannerDef def;
  def.degenerate_both_ways = true;
  const RobotDef robot{0.5, 1.0};
  test::FreeBox<3> env{9, 0.5};
  const auto h = make_euclidean<3>(Vec3(60, 10, -20));
  Rng rng(17);
  std::vector<Vec3> pos;
  while (pos.size() < 50) {
    const Vec3 p(rng.uniform(-8, 8), rng.uniform(-8, 8), rng.uniform(-8, 8));
    bool apart = true;
    for (const Vec3& q : pos) apart = apart && (p - q).norm() > 1.1;
    if (apart) pos.push_back(p);
  }
  Candidates<3> cands;
  Feasibility<3> kept;
  std::vector<Vec3> prev;
  std::array<int, 8> reasons{};
  int skipped = 0;
  for (int round = 0; round < 8; ++round) {
    std::vector<std::uint8_t> moved;
    if (round % 2 == 1) {  // a later push: some robots flagged as moved in the step
      moved.assign(pos.size(), 0);
      for (std::size_t v = 0; v < pos.size(); v += 4 + static_cast<std::size_t>(round)) moved[v] = 1;
    } else if (round > 0) {  // a step: a few robots move (kept apart from the others)
      for (std::size_t v = 0; v < pos.size(); v += 5) {
        const Vec3 to = pos[v] + Vec3(rng.uniform(-1.5, 1.5), rng.uniform(-1.5, 1.5), 0.5);
        bool apart = true;
        for (std::size_t w = 0; w < pos.size(); ++w) apart = apart && (w == v || (to - pos[w]).norm() > 1.1);
        if (apart) pos[v] = to;
      }
    }
    std::vector<std::uint8_t> moved_now(pos.size(), 0);
    for (std::size_t v = 0; v < pos.size() && !prev.empty(); ++v) moved_now[v] = !(prev[v] == pos[v]);
    kept.note_moves(moved_now, !prev.empty());
    prev = pos;
    EdgeFacts<3> facts;
    facts.cx = RipsComplex<3>::build(pos, def.R);
    const CsrGraph sensing = CsrGraph::from_edges(static_cast<int>(pos.size()), facts.cx.edges());
    kept.bodies.build(pos, def.R);
    kept.index_sensing(pos, sensing, robot.radius, def.R);
    Feasibility<3> fresh;
    fresh.note_moves(std::vector<std::uint8_t>(pos.size(), 1), false);
    fresh.bodies.build(pos, def.R);
    fresh.index_sensing(pos, sensing, robot.radius, def.R);
    const StepView<3> s{def, robot, env, *h, pos};
    CandidateStream<3> stream = cands.degenerate_candidates(s, facts, 1, kept, true, moved);
    std::vector<std::uint8_t> streamed(cands.edge_found.size(), 0);
    std::vector<int> va, vb;
    for (Candidate<3> c; stream.next(c);) {
      const auto i = static_cast<std::size_t>(stream.last_index());
      streamed[i] = 1;
      const Reject want = fresh.feasible(s, sensing, c, vb, nullptr, moved);
      ASSERT_EQ(kept.feasible_edge(s, sensing, c, i, va, moved), want) << round << " " << i;
      if (want == Reject::None) {
        ASSERT_EQ(va, vb);
      }
      ++reasons[static_cast<std::size_t>(want)];
    }
    for (std::size_t i = 0; i < streamed.size(); ++i) {
      if (streamed[i]) continue;
      const auto& dc = cands.edge_found[i];
      const Candidate<3> c{dc.key, FrontierKind::Degenerate1, dc.p};
      // Passed over: rejected for the kept reason, or (a kept sensing edge) for a body that came
      // within 2r since; never feasible.
      const Reject got = fresh.feasible(s, sensing, c, vb, nullptr, moved);
      const Reject was = kept.edge_blocked[i].reason;
      if (!(was == Reject::CutsSensingEdge && got == Reject::BodyOverlap)) {
        ASSERT_EQ(got, was) << round << " " << i;
      }
      ++skipped;
    }
    EXPECT_EQ(stream.skipped(), static_cast<int>(streamed.size()) -
                                    static_cast<int>(std::count(streamed.begin(), streamed.end(), 1)));
  }
  EXPECT_GT(skipped, 100);
  for (const Reject r : {Reject::Obstacle, Reject::BodyOverlap, Reject::CutsSensingEdge, Reject::None})
    EXPECT_GT(reasons[static_cast<std::size_t>(r)], 0) << to_string(r);
}

}  // namespace
}  // namespace ripsnav::planner_detail
