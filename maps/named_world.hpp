// A world named the short way, as `ripsnav complex --map` and the bindings' load_world() take it:
// a built-in generator name (a name wins over a file of that name), else a map file read by the
// scenario's loaders (maps/scenario.hpp) with every option at its default, its format from the
// extension. (A scenario's `map:` section gives the loaders' options.)
#pragma once
#include <cstdint>
#include <optional>
#include <string>

#include "maps/scenario.hpp"

namespace ripsnav {

struct NamedWorldDef {
  std::optional<std::uint64_t> seed;  // built-in maps only (default 1)
  int dim = 0;                        // 0: either; else the map must have this dimension
  std::string wanted_by;              // who wants `dim`, for the message ("pts.csv" holds 2D points)
  std::string map_label = "--map";    // the InputError file of a bad name / dimension
  std::string seed_label = "--map-seed";
};

// InputError (named by the labels) for an unknown name, a seed with a file, a dimension mismatch;
// the loaders' errors name the map file.
ScenarioWorld load_named_world(const std::string& map, const NamedWorldDef& def = {});

}  // namespace ripsnav
