#include "maps/named_world.hpp"

#include <variant>

#include "maps/generators.hpp"
#include "maps/input_error.hpp"
#include "maps/world_json.hpp"

namespace ripsnav {
namespace {

std::string quote_arg(const std::string& s) { return "'" + s + "'"; }

}  // namespace

ScenarioWorld load_named_world(const std::string& map, const NamedWorldDef& def) {
  auto check_dim = [&](int map_dim, const std::string& what) {
    if (def.dim != 0 && map_dim != def.dim)
      throw InputError(def.map_label, what + " is a " + std::to_string(map_dim) + "D map, but " +
                                          def.wanted_by + " holds " + std::to_string(def.dim) +
                                          "D points");
  };
  Scenario s;
  s.file = def.map_label;
  if (const auto info = find_builtin(map)) {
    check_dim(info->dim, "built-in " + quote_arg(map));
    s.dim = info->dim;
    s.map.source = MapSource::Builtin;
    s.map.builtin = map;
    s.map.seed = def.seed.value_or(1);
    return load_world(s);
  }
  const std::optional<MapSource> source = map_source_of_file(map);
  if (!source) {
    std::string names;
    for (const auto& b : builtin_maps()) (names += names.empty() ? "" : ", ") += b.name;
    throw InputError(def.map_label, "expected a built-in map (" + names +
                                        ") or a map file (.map, .yaml, .yml, .off, .obj, .stl, "
                                        ".json, .bt), got " +
                                        quote_arg(map));
  }
  if (def.seed)
    throw InputError(def.seed_label,
                     "only built-in maps have a seed; " + quote_arg(map) + " is a map file");
  if (*source == MapSource::WorldJson) {
    AnyWorld w = read_world_json(map);
    check_dim(std::holds_alternative<World2>(w) ? 2 : 3, quote_arg(map));
    if (auto* w2 = std::get_if<World2>(&w)) return {std::move(*w2), {}, 0};
    return {std::move(std::get<World3>(w)), {}, 0};
  }
  const int file_dim = *source == MapSource::Mesh || *source == MapSource::OctoMap ? 3 : 2;
  check_dim(file_dim, quote_arg(map) + " (" + to_string(*source) + ")");
  s.dim = file_dim;
  s.map.source = *source;
  s.map.file = map;
  return load_world(s);
}

}  // namespace ripsnav
