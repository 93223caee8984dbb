#include "maps/scenario.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "maps/input_error.hpp"
#include "maps/map_text.hpp"

// The reading of a scenario is in scenario_parse.cpp (top level, reader) and
// scenario_sections.cpp (map, robots, goal, planner, events); the resolved-YAML writer in
// scenario_yaml.cpp; the world, positions and free-space checks in scenario_world.cpp.

namespace ripsnav {

const char* to_string(MapSource v) {
  switch (v) {
    case MapSource::Builtin:
      return "builtin";
    case MapSource::MovingAi:
      return "movingai";
    case MapSource::Ros:
      return "ros";
    case MapSource::Mesh:
      return "mesh";
    case MapSource::WorldJson:
      return "world";
    case MapSource::OctoMap:
      return "octomap";
  }
  return "?";
}
const char* to_string(UnknownCells v) { return v == UnknownCells::Free ? "free" : "occupied"; }
const char* to_string(Heuristic v) { return v == Heuristic::Euclidean ? "euclidean" : "geodesic"; }
const char* to_string(PlannerMode v) {
  return v == PlannerMode::Decentralized ? "decentralized" : "centralized";
}
const char* to_string(TailRule v) { return v == TailRule::Naive ? "naive" : "deepest"; }
const char* to_string(MotionMode v) {
  return v == MotionMode::Sequential ? "sequential" : "concurrent";
}
const char* to_string(GoalRegion v) { return v == GoalRegion::Ball ? "ball" : "geodesic"; }

std::optional<MapSource> map_source_of_file(std::string_view file) {
  using maptext::iequals_suffix;
  if (iequals_suffix(file, ".map")) return MapSource::MovingAi;
  if (iequals_suffix(file, ".yaml") || iequals_suffix(file, ".yml")) return MapSource::Ros;
  if (iequals_suffix(file, ".off") || iequals_suffix(file, ".obj") || iequals_suffix(file, ".stl"))
    return MapSource::Mesh;
  if (iequals_suffix(file, ".json")) return MapSource::WorldJson;
  if (iequals_suffix(file, ".bt")) return MapSource::OctoMap;
  return std::nullopt;
}

double auto_goal_radius(int dim, std::int64_t n, double R, double delta) {
  const double a = R - delta;
  const double count = static_cast<double>(std::max<std::int64_t>(n, 1));
  if (dim == 2) return a * std::sqrt(count * (std::sqrt(3.0) / 2.0) / std::numbers::pi) + a;
  // fcc/tetrahedral lattice: a^3 / sqrt(2) per robot.
  return a * std::cbrt(count / std::sqrt(2.0) * 3.0 / (4.0 * std::numbers::pi)) + a;
}

GoalRegion goal_region(const Scenario& s) {
  if (s.goal.region) return *s.goal.region;
  return s.heuristic == Heuristic::Geodesic ? GoalRegion::Geodesic : GoalRegion::Ball;
}

double goal_radius(const Scenario& s, std::int64_t n) {
  return s.goal.radius ? *s.goal.radius : auto_goal_radius(s.dim, n, s.radius, s.delta);
}

Scenario default_scenario() {
  static constexpr const char* kText =
      "dim: 2\n"
      "map: {builtin: thesis-dense, seed: 1}\n"
      "robots: {count: 35, seed: 1}\n"
      "heuristic: geodesic\n"
      "mode: centralized\n"
      "max_steps: 5000\n";
  return parse_scenario(kText, "thesis-dense");
}

void check_mode(const Scenario& s) {
  if (s.goal.region == GoalRegion::Geodesic && s.heuristic != Heuristic::Geodesic)
    throw scenario_error(s, "goal.region",
                         "region: geodesic measures the geodesic distance field: it needs "
                         "heuristic: geodesic (use region: ball with heuristic: euclidean)");
  if (s.mode == PlannerMode::Decentralized && s.planner.tail == TailRule::Naive)
    throw scenario_error(s, "planner.tail",
                         "tail: naive (the Fig. 4.4 counterexample) exists only in mode: centralized");
}

InputError scenario_error(const Scenario& s, std::string_view key, const std::string& message) {
  // The key itself, else its closest written parent ("robots.start" -> "robots").
  for (std::string_view k = key; !k.empty();) {
    for (const auto& [name, at] : s.marks.at)
      if (name == k) return InputError(s.file, at[0], at[1], message);
    const std::size_t dot = k.rfind('.');
    k = dot == std::string_view::npos ? std::string_view() : k.substr(0, dot);
  }
  return InputError(s.file, message);
}

}  // namespace ripsnav
