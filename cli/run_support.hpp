// Helpers shared by the mission commands (run, agent): command line overrides, and rendering a
// finished run.
#pragma once
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "geometry/types.hpp"
#include "maps/scenario.hpp"

namespace ripsnav::cli {

// Applies --robots/--seed/--map-seed/--max-steps/--heuristic; InputError naming the option.
void apply_overrides(Scenario& s, std::optional<std::int64_t> robots,
                     std::optional<std::uint64_t> seed, std::optional<std::uint64_t> map_seed,
                     std::optional<std::int64_t> max_steps, const std::string& heuristic);
// Applies --pushes (auto | 1..100000) and --motion ("" leaves the scenario's value).
void apply_planner_overrides(Scenario& s, const std::string& pushes, const std::string& motion);
// Runs `ripsnav render DIR [--video FILE]` as a child of this executable (a relative FILE goes
// inside DIR); InputError on failure.
void render_run(const std::string& dir, const std::string& video);

}  // namespace ripsnav::cli
