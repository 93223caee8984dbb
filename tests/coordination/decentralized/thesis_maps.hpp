// Test helper: the thesis maps' worlds and geodesic fields, each built once per test (most of a
// seeded random-mission test's time otherwise), and the latency laws the differential tests use.
#pragma once
#include <cstdint>
#include <map>
#include <memory>
#include <string>

#include "coordination/mission/heuristic.hpp"
#include "coordination/mission/world_env.hpp"
#include "maps/generators.hpp"

namespace ripsnav::test {

inline constexpr const char* kThesisMaps[] = {"thesis-free", "thesis-sparse", "thesis-dense"};
inline constexpr const char* kLatencies[] = {"const:0", "const:1", "uniform:0.1:1.0", "uniform:0:5", "exp:0.5"};

struct ThesisMap {
  Generated<2> g;
  std::unique_ptr<WorldEnvironment<2>> env;
  std::unique_ptr<GoalHeuristic<2>> h;
};

class ThesisMaps {
 public:
  ThesisMap& get(const char* map, std::uint64_t seed) {
    auto& w = maps_[std::string(map) + "/" + std::to_string(seed)];
    if (!w) {
      w = std::make_unique<ThesisMap>(ThesisMap{generate2(GeneratorDef{map, seed, 1.0}), nullptr, nullptr});
      w->env = std::make_unique<WorldEnvironment<2>>(w->g.world, w->g.r, w->g.R);
      w->h = make_geodesic<2>(*w->env, w->g.goal, {}, w->g.r);
    }
    return *w;
  }

 private:
  std::map<std::string, std::unique_ptr<ThesisMap>> maps_;
};

// An empty strip with the goal 1,000 up (R = 10, r = 1, delta = 1.5), for hand-built teams. Not
// copyable: the environment refers to the world.
struct OpenStrip {
  World2 world = World2::create(Aabb2{{-50, -50}, {50, 1050}}, {}, "test");
  WorldEnvironment<2> env{world, 1.0, 10.0};
  std::unique_ptr<GoalHeuristic<2>> h = make_euclidean<2>(Vec2(0, 1000));
  PlannerDef def = [] {
    PlannerDef d;
    d.R = 10;
    d.delta = 1.5;
    return d;
  }();
  OpenStrip() = default;
  OpenStrip(const OpenStrip&) = delete;
  OpenStrip& operator=(const OpenStrip&) = delete;
};

}  // namespace ripsnav::test
