#include "coordination/dds/dds_planner.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <optional>
#include <vector>

#include "coordination/dds/dds_transport.hpp"
#include "coordination/mission/step_decision.hpp"
#include "coordination/dds/dds_world_protocol.hpp"
#include "geometry/assert.hpp"
#include "geometry/predicates.hpp"
#include "topology/graph.hpp"

namespace ripsnav {
namespace {

using Clock = std::chrono::steady_clock;

template <int D>
Vec<D> vec_at(const Message& m, std::size_t at) {
  Vec<D> p;
  for (int d = 0; d < D; ++d) p[d] = m.values[at + static_cast<std::size_t>(d)];
  return p;
}

}  // namespace

template <int D>
struct DdsPlanner<D>::Impl {
  PlannerDef pdef;
  RobotDef rdef;
  Environment<D>& env;
  DdsRunDef def;

  int n = 0, world = -1;
  std::unique_ptr<DdsTransport> tr;
  std::vector<char> ready;
  std::vector<int> ready_from;  // [process] the robot whose READY came (names its participant)
  int ready_count = 0;
  std::uint64_t epoch = 0;
  std::vector<Vec<D>> pos;
  std::uint64_t queries = 0, out_of_range = 0;
  double answer_ms = 0;  // computing sensing answers (RIPSNAV_DEBUG_DEC prints it)
  std::string cancel_reason;
  Vec<D> agents_goal = Vec<D>::Zero(), goal = Vec<D>::Zero();  // what the agents have, what they need

  // This step's reports.
  bool decided = false;
  int refused_by = -1;  // a robot that refused this step
  int tail = -1, head = -1, examined = 0, viewer_count = 0;
  bool bridge = false;
  CandidateKey key;
  Vec<D> f = Vec<D>::Zero();
  std::map<int, Move<D>> committed;
  std::vector<int> viewers;
  std::vector<std::vector<int>> nbr_lists[3];
  std::vector<int> fences;
  // [robot] the parts its REPORTs of this step covered (bit 0 Decide, bit 1 Path), and its
  // counts per stage (the last report's: one writer per process delivers in order).
  std::vector<std::uint8_t> reported;
  std::vector<std::array<std::uint64_t, 7>> counts;

  Impl(const PlannerDef& p, const RobotDef& r, Environment<D>& e, const DdsRunDef& d)
      : pdef(p), rdef(r), env(e), def(d) {
    for (int k = 0; k < D; ++k) agents_goal[k] = goal[k] = d.goal[static_cast<std::size_t>(k)];
  }

  ~Impl() {
    if (!tr) return;
    if (std::getenv("RIPSNAV_DEBUG_DEC") != nullptr)
      std::fprintf(stderr, "dds world: %llu sensing points queried over %llu steps, %llu out of range, answers computed in %.1f ms\n",
                   static_cast<unsigned long long>(queries), static_cast<unsigned long long>(epoch),
                   static_cast<unsigned long long>(out_of_range), answer_ms);
    try {
      Message q;
      q.stage = ddsrun::kWorldStage;
      q.ids[5] = ddsrun::kQuit;
      q.epoch = epoch;
      tr->broadcast(world, q);
      tr->flush(1000);  // the agents exit on QUIT; a dead one is the caller's to reap
    } catch (const std::exception&) {
      // Shutting down: the agent processes also exit when their parent does.
    }
  }

  bool aborted() const { return def.abort && def.abort(); }

  void setup(int robots) {
    n = robots;
    world = n;
    if (def.launch) def.launch(n, def);
    DdsDef dd;
    dd.domain_id = def.domain_id;
    dd.local_robots = {world};
    dd.robots = n + 1;
    dd.max_participants = ddsrun::participants_for(def.processes);
    dd.config_file = def.config_file;
    dd.partition = ddsrun::world_partition(def.partition);
    tr = std::make_unique<DdsTransport>(dd);
    tr->on_receive(world, [this](const Message& m) { on_message(m); });
    ready.assign(static_cast<std::size_t>(def.processes), 0);
    ready_from.assign(static_cast<std::size_t>(def.processes), -1);
    for (auto& l : nbr_lists) l.assign(static_cast<std::size_t>(n), {});
    fences.assign(static_cast<std::size_t>(n), 0);
    const auto deadline = Clock::now() + std::chrono::duration<double, std::milli>(def.start_timeout_ms);
    while (ready_count < def.processes) {
      if (aborted()) throw DdsStartError("the agent processes stopped before the first step");
      if (Clock::now() >= deadline)
        throw DdsStartError("only " + std::to_string(ready_count) + " of " +
                            std::to_string(def.processes) + " agent processes came up within " +
                            std::to_string(static_cast<int>(def.start_timeout_ms / 1000)) + " s");
      tr->poll(5.0);
    }
    // READY says the process's writer and readers matched ours; not that our writer matched its
    // reader (discovery matches each side on its own). A START written before that match is
    // lost (volatile topic) and its step hangs until the timeout, so wait for that match too.
    const auto reached = [&] {
      for (const int r : ready_from)
        if (!tr->reaches(r)) return false;
      return true;
    };
    while (!reached()) {
      if (aborted()) throw DdsStartError("the agent processes stopped before the first step");
      if (Clock::now() >= deadline)
        throw DdsStartError("the world's writer did not match every agent process's reader within " +
                            std::to_string(static_cast<int>(def.start_timeout_ms / 1000)) + " s");
      tr->poll(5.0);
    }
  }

  // One robot's sensing batch as its QUERY parts arrive (its process writes them in order).
  struct Batch {
    std::int32_t seq = -1;
    int total = 0;
    std::vector<std::int32_t> kinds;
    std::vector<Vec<D>> a, b;
  };
  std::vector<Batch> batches;  // [robot]
  std::vector<std::uint8_t> answers;

  bool sense_one(int r, std::int32_t kind, const Vec<D>& a, const Vec<D>& b) {
    const Vec<D>& self = pos[static_cast<std::size_t>(r)];  // this step's (range counts only)
    // The agent's LocalSensor contract: points within R of the robot (counted, as WorldSensor).
    switch (kind) {
      case ddsrun::kBodyFits:
        queries += 1;
        out_of_range += within<D>(a, self, pdef.R) ? 0 : 1;
        return env.body_fits(a);
      case ddsrun::kSweptClear:
      case ddsrun::kSightClear:
        queries += 2;
        out_of_range += (within<D>(a, self, pdef.R) ? 0 : 1) + (within<D>(b, self, pdef.R) ? 0 : 1);
        return kind == ddsrun::kSweptClear ? env.swept_clear(a, b) : env.sight_clear(a, b);
      default: RIPSNAV_ASSERT(false, "unknown sensing query kind");
    }
    return false;
  }

  void answer(const Message& m) {
    const auto t0 = Clock::now();
    const int r = m.sender;
    if (batches.size() < static_cast<std::size_t>(n)) batches.resize(static_cast<std::size_t>(n));
    Batch& bt = batches[static_cast<std::size_t>(r)];
    if (bt.seq != m.ids[1]) {  // a new batch (one at a time per robot: its agent waits)
      bt.seq = m.ids[1];
      bt.total = m.ids[4];
      bt.kinds.clear();
      bt.a.clear();
      bt.b.clear();
    }
    for (int j = 0; j < m.ids[3]; ++j) {
      bt.kinds.push_back(m.ids[j == 0 ? 0 : 2]);
      bt.a.push_back(vec_at<D>(m, static_cast<std::size_t>(2 * D * j)));
      bt.b.push_back(vec_at<D>(m, static_cast<std::size_t>(2 * D * j + D)));
    }
    if (static_cast<int>(bt.kinds.size()) < bt.total) return;
    answers.assign(bt.kinds.size(), 0);
    for (std::size_t i = 0; i < bt.kinds.size(); ++i) {
      const std::int32_t k = bt.kinds[i];
      if ((k & ddsrun::kIfPrev) != 0 && (i == 0 || answers[i - 1] == 0)) continue;
      answers[i] = sense_one(r, k & ~ddsrun::kIfPrev, bt.a[i], bt.b[i]) ? 1 : 0;
    }
    answer_ms += std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
    const std::size_t per = ddsrun::kAnswersPerChunk;
    for (std::size_t at = 0, c = 0; at < answers.size() || c == 0; at += per, ++c) {
      Message out;
      out.stage = ddsrun::kWorldStage;
      out.epoch = m.epoch;
      out.ids[5] = ddsrun::kAnswer;
      out.ids[1] = bt.seq;
      out.ids[2] = static_cast<std::int32_t>(c);
      const std::size_t cnt = std::min(per, answers.size() - std::min(at, answers.size()));
      out.ids[3] = static_cast<std::int32_t>(cnt);
      for (std::size_t i = 0; i < cnt; ++i)
        if (answers[at + i] != 0) out.values[i / 32] += static_cast<double>(std::uint64_t{1} << (i % 32));
      tr->send(world, r, out);
    }
    bt.seq = -1;
  }

  void on_message(const Message& m) {
    if (m.stage != ddsrun::kWorldStage || m.sender < 0 || m.sender >= n) return;
    const int k = m.ids[5];
    if (k == ddsrun::kReady) {
      const int p = m.ids[0];
      if (p >= 0 && p < def.processes && ready[static_cast<std::size_t>(p)] == 0) {
        ready[static_cast<std::size_t>(p)] = 1;
        ready_from[static_cast<std::size_t>(p)] = m.sender;
        ++ready_count;
      }
      return;
    }
    // Sensing is answered in any step: an agent still busy with a cancelled step waits for it.
    if (k == ddsrun::kQuery) {
      answer(m);
      return;
    }
    if (m.epoch != epoch) return;  // an earlier step's late report
    const auto r = static_cast<std::size_t>(m.sender);
    switch (k) {
      case ddsrun::kCommit: committed[m.sender] = Move<D>{m.sender, vec_at<D>(m, 0), vec_at<D>(m, 3)}; break;
      case ddsrun::kPush: head = m.sender; break;
      case ddsrun::kRefused:
        if (refused_by < 0) refused_by = m.sender;
        break;
      case ddsrun::kViewers:
        for (int i = 0; i < m.ids[1]; ++i) viewers.push_back(static_cast<int>(m.values[static_cast<std::size_t>(i)]));
        break;
      case ddsrun::kDecided:
        decided = true;
        tail = m.ids[0];
        key = CandidateKey{};
        key.kind = static_cast<std::int8_t>(m.ids[1]);
        for (int i = 0; i < 3; ++i) key.simplex[static_cast<std::size_t>(i)] = m.ids[2 + i];
        key.key = m.values[0];
        f = vec_at<D>(m, 1);
        examined = static_cast<int>(m.values[4]);
        key.sample = static_cast<int>(m.values[5]);
        key.side = static_cast<std::int8_t>(m.values[6]);
        viewer_count = static_cast<int>(m.values[7]);
        bridge = m.ids[6] != 0;
        RIPSNAV_ASSERT(static_cast<int>(viewers.size()) == viewer_count,
                       "DECIDED before all its VIEWERS chunks (one writer delivers in order)");
        break;
      case ddsrun::kNbrs:
        if (reported[r] != 0) break;  // the lists come once, before the first REPORT
        RIPSNAV_ASSERT(ddsrun::nbr_count(m) >= 0 && ddsrun::nbr_count(m) <= ddsrun::kNbrsPerMessage,
                       "a NBRS message holds at most kNbrsPerMessage neighbours");
        for (int i = 0; i < ddsrun::nbr_count(m); ++i) {
          const auto [j, lists] = ddsrun::get_nbr(m, i);
          for (int l = 0; l < 3; ++l)
            if ((lists >> l & 1) != 0) nbr_lists[l][r].push_back(j);
        }
        break;
      case ddsrun::kReport:
        reported[r] |= m.ids[1] == ddsrun::kReportPath ? 2 : 1;
        fences[r] = m.ids[0];
        for (std::size_t s = 0; s < counts[r].size(); ++s)
          counts[r][s] = static_cast<std::uint64_t>(m.values[s]);
        break;
      default: break;
    }
  }

  // The push in execution order (head first), once every robot of it has committed.
  std::optional<std::vector<Move<D>>> chain() const { return push_chain<D>(committed, head, tail); }

  // Polls until done() or the deadline / abort; false when it gave up.
  template <class Done>
  bool wait(Done done, Clock::time_point deadline, const char* what) {
    while (!done()) {
      if (aborted()) {
        cancel_reason = std::string("stopped while waiting for ") + what;
        return false;
      }
      if (Clock::now() >= deadline) {
        cancel_reason = std::string("timed out waiting for ") + what;
        return false;
      }
      tr->poll(2.0);
    }
    return true;
  }

  StepPlan<D> plan(std::span<const Vec<D>> p) {
    if (!tr) setup(static_cast<int>(p.size()));
    const auto t0 = Clock::now();  // after startup: the step's own time
    RIPSNAV_ASSERT(static_cast<int>(p.size()) == n, "the DDS team cannot change size");
    pos.assign(p.begin(), p.end());
    ++epoch;
    decided = false;
    refused_by = -1;
    tail = head = -1;
    examined = viewer_count = 0;
    bridge = false;
    committed.clear();
    viewers.clear();
    counts.assign(static_cast<std::size_t>(n), {});
    for (auto& l : nbr_lists)
      for (auto& v : l) v.clear();
    std::fill(fences.begin(), fences.end(), 0);
    reported.assign(static_cast<std::size_t>(n), 0);
    cancel_reason.clear();

    if (goal != agents_goal) {
      Message g;
      g.stage = ddsrun::kWorldStage;
      g.epoch = epoch;
      g.ids[5] = ddsrun::kGoal;
      for (int d = 0; d < D; ++d) g.values[static_cast<std::size_t>(d)] = goal[d];
      tr->broadcast(world, g);
      agents_goal = goal;
    }
    for (int i = 0; i < n; ++i) {
      Message s;
      s.stage = ddsrun::kWorldStage;
      s.epoch = epoch;
      s.ids[5] = ddsrun::kStart;
      s.ids[0] = 0;  // roster minimum: the mission renumbers the active team 0..n-1
      for (int d = 0; d < D; ++d) s.values[static_cast<std::size_t>(d)] = p[static_cast<std::size_t>(i)][d];
      tr->send(world, i, s);
    }
    const auto deadline = t0 + std::chrono::duration_cast<Clock::duration>(
                                    std::chrono::duration<double, std::milli>(def.step_timeout_ms));
    StepPlan<D> plan;
    plan.decentralized = true;
    plan.net.robots = n;
    std::optional<std::vector<Move<D>>> moves;
    const bool ok = wait(
        [&] {
          if (refused_by >= 0) return true;
          if (!decided) return false;
          if (tail < 0) return true;
          moves = chain();
          return moves.has_value();
        },
        deadline, "the agents' decision");
    if (ok && refused_by >= 0) {
      cancel_reason = "robot " + std::to_string(refused_by) +
                      " refused the step (a HELLO arrived after its discovery window)";
      plan.status = PlanStatus::Cancelled;
      return plan;
    }
    if (!ok) {
      if (std::getenv("RIPSNAV_DEBUG_DEC") != nullptr)
        std::fprintf(stderr, "dds step %llu cancelled: decided %d tail %d head %d committed %zu\n",
                     static_cast<unsigned long long>(epoch), decided ? 1 : 0, tail, head,
                     committed.size());
      plan.status = PlanStatus::Cancelled;
      return plan;
    }
    // Reporting (component counts, traffic), as DecentralizedPlanner reads from its agents: every
    // robot's Decide report, and the Path report of each robot of the push.
    const auto all_reported = [&] {
      for (int i = 0; i < n; ++i) {
        const auto r = static_cast<std::size_t>(i);
        const std::uint8_t want = committed.count(i) != 0 ? 3 : 1;
        if ((reported[r] & want) != want) return false;
      }
      return true;
    };
    if (!wait(all_reported, deadline, "the agents' step reports")) {
      plan.status = PlanStatus::Cancelled;
      return plan;
    }
    fill_report(plan);
    plan.candidates_examined = examined;
    plan.net.converge_sim_ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
    if (tail < 0) {
      plan.status = PlanStatus::FixedPoint;
      return plan;
    }
    RIPSNAV_ASSERT(moves->size() == committed.size(), "committed robots off the path");
    fill_moved_plan<D>(plan, key, f, tail, viewers, bridge, std::move(*moves));
    return plan;
  }

  void fill_report(StepPlan<D>& plan) const {
    std::vector<std::array<int, 2>> e[3];
    for (int l = 0; l < 3; ++l)
      for (int i = 0; i < n; ++i)
        for (const int j : nbr_lists[l][static_cast<std::size_t>(i)])
          if (j > i) e[l].push_back({i, j});
    std::vector<int> scratch;
    plan.comm_components = count_components(n, e[0], scratch);
    plan.sensing_components = count_components(n, e[1], scratch);
    plan.motion_components = count_components(n, e[2], scratch);
    int total = 0;
    for (const int x : fences) total += x;
    plan.num_fences = total;
    std::array<std::uint64_t, 7> by_stage{};
    for (const auto& c : counts)
      for (std::size_t s = 0; s < by_stage.size(); ++s) by_stage[s] += c[s];
    plan.net.by_stage = by_stage;
    plan.net.messages = 0;
    for (const auto x : by_stage) plan.net.messages += x;
  }
};

template <int D>
DdsPlanner<D>::DdsPlanner(const PlannerDef& pdef, const RobotDef& rdef, Environment<D>& env,
                          const DdsRunDef& def)
    : impl_(std::make_unique<Impl>(pdef, rdef, env, def)) {
  RIPSNAV_ASSERT(def.processes >= 1, "at least one agent process");
}
template <int D>
DdsPlanner<D>::~DdsPlanner() = default;
template <int D>
void DdsPlanner<D>::set_heuristic(const GoalHeuristic<D>* h) {
  if (h != nullptr) impl_->goal = h->goal();
}
template <int D>
StepPlan<D> DdsPlanner<D>::plan(std::span<const Vec<D>> pos, bool) {
  return impl_->plan(pos);
}
template <int D>
std::uint64_t DdsPlanner<D>::sensor_queries() const {
  return impl_->queries;
}
template <int D>
std::uint64_t DdsPlanner<D>::sensor_out_of_range() const {
  return impl_->out_of_range;
}
template <int D>
const std::string& DdsPlanner<D>::cancel_reason() const {
  return impl_->cancel_reason;
}

template class DdsPlanner<2>;
template class DdsPlanner<3>;

}  // namespace ripsnav
