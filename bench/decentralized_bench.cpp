// Per-step cost of the decentralized runtime (one simulated epoch: every agent, every message,
// the discrete-event loop) against the centralized planner on the same steps. The mission is the
// planner benchmark's (scaled thesis-sparse, euclidean heuristic); both planners plan the same
// positions at every step and the centralized plan is executed, so the two columns measure the
// same sequence of configurations. Counters: median/p90 of each, their ratio, messages per robot.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <vector>

#include "coordination/decentralized/decentralized.hpp"
#include "bench/bench_team.hpp"
#include "coordination/planner/planner.hpp"
#include "coordination/mission/world_env.hpp"

namespace ripsnav {
namespace {

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}
double p90(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[std::min(v.size() - 1, v.size() * 9 / 10)];
}

template <int D>
void dec_bench(benchmark::State& state, const char* latency, double loss) {
  const int n = static_cast<int>(state.range(0));
  bench_team::Team<D> t(n);
  std::vector<Vec<D>> pos = t.pos;
  const PlannerDef& def = t.pdef;
  const RobotDef& robot = t.robot;
  WorldEnvironment<D>& env = *t.env;
  const auto& h = t.h;
  Planner<D> central(def, robot, env);
  central.set_heuristic(h.get());
  DecentralizedDef dd;
  dd.net.latency = parse_latency(latency);
  dd.net.loss = loss;
  DecentralizedPlanner<D> dec(def, robot, env, dd);
  dec.set_heuristic(h.get());
  std::vector<double> tc, td, msgs;
  long differ = 0;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    const StepPlan<D> a = central.plan(pos);
    const auto t1 = std::chrono::steady_clock::now();
    const StepPlan<D> b = dec.plan(pos);
    const auto t2 = std::chrono::steady_clock::now();
    tc.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
    td.push_back(std::chrono::duration<double, std::milli>(t2 - t1).count());
    msgs.push_back(static_cast<double>(b.net.messages) / n);
    differ += a.path != b.path;
    for (const Move<D>& mv : a.moves) pos[static_cast<std::size_t>(mv.robot)] = mv.to;
    benchmark::DoNotOptimize(b.tail);
  }
  state.counters["central_median_ms"] = median(tc);
  state.counters["dec_median_ms"] = median(td);
  state.counters["dec_p90_ms"] = p90(td);
  state.counters["ratio"] = median(td) / std::max(1e-9, median(tc));
  state.counters["msg_per_robot"] = median(msgs);
  state.counters["differ"] = static_cast<double>(differ);  // must be 0
}

void BM_DecentralizedStep2D(benchmark::State& s) { dec_bench<2>(s, "uniform:0.1:1.0", 0.0); }
void BM_DecentralizedStepLossy2D(benchmark::State& s) { dec_bench<2>(s, "uniform:0.1:1.0", 0.1); }
void BM_DecentralizedStep3D(benchmark::State& s) { dec_bench<3>(s, "uniform:0.1:1.0", 0.0); }

// Fixed iteration counts: the same steps on every run. The first step (everything built from
// scratch in the centralized planner) is included in both columns.
BENCHMARK(BM_DecentralizedStep2D)->Arg(100)->Arg(1000)->Iterations(40)
    ->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_DecentralizedStepLossy2D)->Arg(100)->Arg(1000)->Iterations(20)
    ->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_DecentralizedStep3D)->Arg(1000)->Iterations(20)->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace
}  // namespace ripsnav
