// The team of the planner benches, built through the mission API's scenario helpers
// (coordination/mission/session.hpp): the built-in thesis-sparse (2D) or 3d-sparse (3D) map at
// the scale whose start region holds n robots at the default density, default R, r and delta,
// euclidean heuristic (the geodesic field is computed once per mission, not a per-step cost).
#pragma once
#include <algorithm>
#include <cmath>
#include <memory>
#include <string>
#include <variant>
#include <vector>

#include "coordination/mission/run_folder.hpp"  // fmt_double
#include "coordination/mission/session.hpp"
#include "coordination/mission/world_env.hpp"
#include "maps/scenario.hpp"

namespace ripsnav::bench_team {

// Scale at which the start region's clear ball roughly holds n robots at density 8 neighbours.
inline double scale_for(int dim, int n) {
  return dim == 2 ? std::clamp(std::sqrt(n / 35.0), 1.0, 10.0) : std::clamp(std::cbrt(n / 50.0), 1.0, 2.0);
}

inline Scenario scenario(int dim, int n) {
  const std::string text = "dim: " + std::to_string(dim) + "\nmap: {builtin: " +
                           (dim == 2 ? "thesis-sparse" : "3d-sparse") + ", seed: 1, scale: " +
                           fmt_double(scale_for(dim, n)) + "}\nrobots: {count: " + std::to_string(n) +
                           ", seed: 1}\nheuristic: euclidean\n";
  return parse_scenario(text, "bench");
}

template <int D>
struct Team {
  explicit Team(int n)
      : s(scenario(D, n)),
        sw(std::make_unique<ScenarioWorld>(load_world(s))),
        world(std::get<WorldOf<D>>(sw->world)),
        env(std::make_unique<WorldEnvironment<D>>(world, s.robots.radius, s.radius)),
        pos(initial_positions<D>(s, *env)),
        pdef(planner_def(s)),
        robot{s.robots.radius, s.robots.max_speed},
        h(scenario_heuristic<D>(s, *env, scenario_point<D>(s.goal.position))) {}
  Scenario s;
  std::unique_ptr<ScenarioWorld> sw;
  const WorldOf<D>& world;
  std::unique_ptr<WorldEnvironment<D>> env;
  std::vector<Vec<D>> pos;
  PlannerDef pdef;
  RobotDef robot;
  std::unique_ptr<GoalHeuristic<D>> h;
};

}  // namespace ripsnav::bench_team
