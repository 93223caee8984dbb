// Helpers shared by the mission commands (run, explain): the built-in default scenario, command
// line overrides, run-folder naming, and rendering a finished run.
#pragma once
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "geometry/types.hpp"
#include "maps/scenario.hpp"

namespace ripsnav::cli {

// A scenario's coordinate list (D values, checked by the scenario loader) as a point.
template <int D>
Vec<D> to_vec(const std::vector<double>& v) {
  Vec<D> p;
  for (int d = 0; d < D; ++d) p[d] = v[static_cast<std::size_t>(d)];
  return p;
}

// The built-in thesis-dense preset with 35 robots (what `ripsnav run` runs without a scenario).
Scenario default_scenario();
// Applies --robots/--seed/--map-seed/--max-steps/--heuristic; InputError naming the option.
void apply_overrides(Scenario& s, std::optional<std::int64_t> robots,
                     std::optional<std::uint64_t> seed, std::optional<std::uint64_t> map_seed,
                     std::optional<std::int64_t> max_steps, const std::string& heuristic);
// The scenario file's stem ("thesis-dense" for the built-in one).
std::string scenario_name(const Scenario& s);
// runs/<scenario>-s<seed>-<UTC timestamp>
std::string default_run_dir(const Scenario& s, std::uint64_t seed);
// scenario.resolved.yaml: every default filled in, headed by the ripsnav version.
void write_resolved_scenario(const std::string& path, const Scenario& s);
// Runs `ripsnav render DIR [--video FILE]` as a child of this executable (a relative FILE goes
// inside DIR); InputError on failure.
void render_run(const std::string& dir, const std::string& video);

}  // namespace ripsnav::cli
