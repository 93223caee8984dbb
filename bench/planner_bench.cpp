// Per-step cost of the centralized planner on scaled built-in maps (thesis-sparse in 2D,
// 3d-sparse in 3D), with and without the per-step certificate. Each iteration is one mission
// step: plan on the current positions, then execute the push, so the team keeps advancing from
// its start cluster as in a real run. The team and map: bench/bench_team.hpp.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <map>
#include <string>
#include <memory>
#include <vector>

#include "bench/bench_team.hpp"
#include "coordination/mission/certificate.hpp"
#include "coordination/mission/schedule.hpp"
#include "coordination/modes/local_planners.hpp"
#include "coordination/planner/planner.hpp"

namespace ripsnav {
namespace {

template <int D>
struct Mission {
  explicit Mission(int n) : team(n) {}
  bench_team::Team<D> team;
  std::unique_ptr<Planner<D>> planner;
  std::unique_ptr<Certifier<D>> cert;
  std::vector<Vec<D>> pos, before;
  Scheduler<D> scheduler;
  int steps = 0;
};

// max_pushes: PlannerDef::max_pushes (1: one push per step; 0: auto).
template <int D>
Mission<D>& mission(int n, int max_pushes = 1) {
  static std::map<std::pair<int, int>, std::unique_ptr<Mission<D>>> cache;
  auto& slot = cache[{n, max_pushes}];
  if (slot) return *slot;
  slot = std::make_unique<Mission<D>>(n);
  Mission<D>& m = *slot;
  bench_team::Team<D>& t = m.team;
  m.pos = t.pos;
  PlannerDef pdef = t.pdef;
  pdef.max_pushes = max_pushes;
  m.planner = std::make_unique<Planner<D>>(pdef, t.robot, *t.env);
  m.planner->set_heuristic(t.h.get());
  m.cert = std::make_unique<Certifier<D>>(t.world, CertDef{t.s.radius, t.s.robots.radius, t.s.robots.max_speed});
  return m;
}

// Steps differ (the team deforms), so the median and p90 say more than the mean.
void quantiles(benchmark::State& state, std::vector<double> ms) {
  if (ms.empty()) return;
  std::sort(ms.begin(), ms.end());
  state.counters["median_ms"] = ms[ms.size() / 2];
  state.counters["p90_ms"] = ms[std::min(ms.size() - 1, ms.size() * 9 / 10)];
}

template <int D>
void step_bench(benchmark::State& state, bool certify, int max_pushes = 1) {
  const int n = static_cast<int>(state.range(0));
  Mission<D>& m = mission<D>(n, max_pushes);
  long moved = 0, fixed = 0, bad = 0, pushes = 0;
  std::vector<double> ms;
  std::array<double, kPlanPhases> phase{};
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    StepPlan<D> plan = m.planner->plan(m.pos);
    m.before = m.pos;
    for (const Move<D>& mv : plan.moves) m.pos[static_cast<std::size_t>(mv.robot)] = mv.to;
    moved += static_cast<long>(plan.moves.size());
    pushes += push_count(plan);
    if (certify)  // the mission's concurrent schedule, which the certificate replays
      m.scheduler.set_times(m.before, plan.moves, m.team.robot.radius, m.team.robot.max_speed, true);
    for (std::size_t p = 0; p < kPlanPhases; ++p) phase[p] += plan.phase_ms[p];
    fixed += plan.status == PlanStatus::FixedPoint;
    if (certify) bad += !m.cert->step(m.steps, m.before, plan.moves, m.pos).ok();
    ++m.steps;
    ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0)
                     .count());
    benchmark::DoNotOptimize(plan.tail);
  }
  quantiles(state, ms);
  static constexpr const char* kNames[] = {"complex", "edges", "graphs", "fences", "search"};
  for (std::size_t p = 0; p < kPlanPhases; ++p)
    state.counters[std::string(kNames[p]) + "_ms"] =
        phase[p] / static_cast<double>(std::max<std::size_t>(1, ms.size()));
  state.counters["robots"] = static_cast<double>(m.pos.size());
  state.counters["moved/step"] = benchmark::Counter(static_cast<double>(moved),
                                                    benchmark::Counter::kAvgIterations);
  state.counters["fixed_points"] = static_cast<double>(fixed);
  state.counters["pushes/step"] = benchmark::Counter(static_cast<double>(pushes),
                                                     benchmark::Counter::kAvgIterations);
  double total = 0;
  for (const double v : ms) total += v;
  state.counters["ms/push"] = total / static_cast<double>(std::max(1L, pushes));
  if (certify) state.counters["violations"] = static_cast<double>(bad);
}

// Certification alone, on the configuration the mission has reached (no push: moves empty).
template <int D>
void certify_bench(benchmark::State& state) {
  Mission<D>& m = mission<D>(static_cast<int>(state.range(0)));
  long bad = 0;
  for (auto _ : state) bad += !m.cert->step(m.steps, m.pos, {}, m.pos).ok();
  state.counters["robots"] = static_cast<double>(m.pos.size());
  state.counters["violations"] = static_cast<double>(bad);
}

// A whole certified mission step through the mission API (Session: events, plan, execute,
// certify, statistics), as `ripsnav run` takes it, without a run folder: wall time per step, and
// the medians of its planning and certificate parts.
// pushes: the scenario's planner.pushes (0: auto, its default). With the centralized planner the
// certificate of a step runs beside the plan of the next (MissionDef::overlap_certificate), so
// the wall time per step is the mission's, not planning plus certificate.
void session_step_bench(benchmark::State& state, int dim, int pushes_per_step = 0) {
  static std::map<std::array<int, 3>, std::unique_ptr<Session>> cache;
  const int n = static_cast<int>(state.range(0));
  auto& slot = cache[{dim, n, pushes_per_step}];
  if (!slot) {
    Scenario sc = bench_team::scenario(dim, n);
    sc.planner.pushes = pushes_per_step;
    sc.max_steps = 100000;
    slot = std::make_unique<Session>(open_session(sc, SessionOptions{}));
  }
  std::vector<double> plan_ms, cert_ms, step_ms;
  long pushes = 0;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    const StepResult& r = slot->step();
    step_ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    plan_ms.push_back(r.stats.compute_ms);
    cert_ms.push_back(r.stats.certify_ms);
    pushes += r.stats.pushes;
  }
  std::sort(plan_ms.begin(), plan_ms.end());
  std::sort(cert_ms.begin(), cert_ms.end());
  std::sort(step_ms.begin(), step_ms.end());
  state.counters["step_median_ms"] = step_ms[step_ms.size() / 2];
  state.counters["plan_median_ms"] = plan_ms[plan_ms.size() / 2];
  state.counters["certify_median_ms"] = cert_ms[cert_ms.size() / 2];
  state.counters["pushes_per_step"] = static_cast<double>(pushes) / static_cast<double>(plan_ms.size());
  state.counters["robots"] = n;
}
void BM_SessionStep2D(benchmark::State& s) { session_step_bench(s, 2); }
void BM_SessionStep3D(benchmark::State& s) { session_step_bench(s, 3); }
// planner.pushes: 1, concurrent motion: issue 21's certified step, as `ripsnav run` takes it.
void BM_SessionStepOnePush2D(benchmark::State& s) { session_step_bench(s, 2, 1); }
void BM_SessionStepOnePush3D(benchmark::State& s) { session_step_bench(s, 3, 1); }

void BM_PlannerStep2D(benchmark::State& s) { step_bench<2>(s, false); }
// planner.pushes: auto (the default of a scenario): every push a step can take.
void BM_PlannerStepPushes2D(benchmark::State& s) { step_bench<2>(s, false, 0); }
void BM_PlannerStepCertified2D(benchmark::State& s) { step_bench<2>(s, true); }
void BM_PlannerStep3D(benchmark::State& s) { step_bench<3>(s, false); }
void BM_PlannerStepCertified3D(benchmark::State& s) { step_bench<3>(s, true); }
void BM_Certify2D(benchmark::State& s) { certify_bench<2>(s); }
void BM_Certify3D(benchmark::State& s) { certify_bench<3>(s); }

// Fixed iteration counts: a step changes the configuration, so every run of the binary measures
// the same sequence of steps (steps 1..K of the mission).
BENCHMARK(BM_SessionStep2D)->Arg(1000)->Arg(10000)->Iterations(30)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_SessionStep3D)->Arg(1000)->Iterations(30)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_SessionStepOnePush2D)->Arg(1000)->Arg(10000)->Iterations(60)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_SessionStepOnePush3D)->Arg(1000)->Iterations(60)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_PlannerStep2D)->Arg(100)->Arg(1000)->Arg(10000)->Iterations(60)
    ->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_PlannerStepPushes2D)->Arg(1000)->Arg(10000)->Iterations(6)
    ->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_PlannerStepCertified2D)->Arg(100)->Arg(1000)->Arg(10000)->Iterations(30)
    ->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Certify2D)->Arg(100)->Arg(1000)->Arg(10000)->Iterations(20)
    ->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_PlannerStep3D)->Arg(1000)->Iterations(60)->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_PlannerStepCertified3D)->Arg(1000)->Iterations(30)->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_Certify3D)->Arg(1000)->Iterations(20)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
}  // namespace ripsnav
