// Message throughput of the simulated network (coordination/sim_network.hpp): 1,000 robots in 2D
// at about 10 neighbours each, loss 0.05, dup 0.01, uniform 0.1..1 ms latency. One iteration is a
// round (every robot broadcasts once, or sends 8 unicasts to a neighbour) delivered to idle.
#include <benchmark/benchmark.h>

#include <cmath>
#include <vector>

#include "coordination/decentralized/sim_network.hpp"
#include "geometry/predicates.hpp"
#include "geometry/rng.hpp"

namespace ripsnav {
namespace {

constexpr int kRobots = 1000;

struct NetFixture {
  SimNetwork net{kRobots, [] {
                   SimNetworkDef d;
                   d.latency = parse_latency("uniform:0.1:1.0");
                   d.loss = 0.05;
                   d.dup = 0.01;
                   d.R = 10;
                   return d;
                 }()};
  std::vector<Vec2> pos;
  std::vector<int> peer;
  std::uint64_t sum = 0;
  NetFixture() {
    Rng rng(1);
    const double half = 5.0 * std::sqrt(double(kRobots));
    for (int i = 0; i < kRobots; ++i) pos.emplace_back(rng.uniform(-half, half), rng.uniform(-half, half));
    net.set_positions(pos);
    for (int r = 0; r < kRobots; ++r) net.on_receive(r, [this](const Message& m) { sum += m.ids[0]; });
    peer.assign(kRobots, -1);
    for (int r = 0; r < kRobots; ++r)
      for (int k = 0; k < kRobots && peer[r] < 0; ++k)
        if (k != r && within<2>(pos[r], pos[k], 10)) peer[r] = k;
  }
};

NetFixture& net_fixture() {
  static NetFixture f;
  return f;
}

void BM_SimNetworkBroadcastRound(benchmark::State& state) {
  NetFixture& f = net_fixture();
  f.net.reset_counters();
  for (auto _ : state) {
    Message m;
    for (int r = 0; r < kRobots; ++r) f.net.broadcast(r, m);
    f.net.run_until_idle();
  }
  state.counters["deliveries/s"] = benchmark::Counter(
      double(f.net.counters().total.delivered), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_SimNetworkBroadcastRound)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_SimNetworkUnicastRound(benchmark::State& state) {
  NetFixture& f = net_fixture();
  f.net.reset_counters();
  for (auto _ : state) {
    Message m;
    for (int r = 0; r < kRobots; ++r)
      for (int j = 0; j < 8 && f.peer[r] >= 0; ++j) f.net.send(r, f.peer[r], m);
    f.net.run_until_idle();
  }
  state.counters["deliveries/s"] = benchmark::Counter(
      double(f.net.counters().total.delivered), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_SimNetworkUnicastRound)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
}  // namespace ripsnav
