// world.json: the exchange format of a built world.
//   2D: {"schema":1,"dim":2,"bounds":{"min":[x,y],"max":[x,y]},
//        "obstacles":[{"polygon":[[x,y],...],"holes":[[[x,y],...],...]}, ...],
//        "source":"...","occupied_fraction":f}
//       polygons CCW, holes CW and present only where an obstacle has some;
//       occupied_fraction only when known.
//   3D: {"schema":1,"dim":3,"bounds":{"min":[x,y,z],"max":[x,y,z]},
//        "triangles":[[[x,y,z],[x,y,z],[x,y,z]],...],"source":"..."}
// Numbers are written in the shortest form that parses back to the same double (std::to_chars),
// so write -> read -> write is bit-identical. The reader rejects unknown keys, wrong types and
// anything World2::create / World3::create refuse, as InputError with the line and column of the
// offending value.
#pragma once
#include <string>
#include <string_view>
#include <variant>

#include "geometry/world.hpp"

namespace ripsnav {

std::string world_to_json(const World2& world);
std::string world_to_json(const World3& world);
// Writes the file; InputError(path, ...) if it cannot be written.
void write_world_json(const std::string& path, const World2& world);
void write_world_json(const std::string& path, const World3& world);

using AnyWorld = std::variant<World2, World3>;

AnyWorld parse_world_json(std::string_view text, const std::string& file_label);
AnyWorld read_world_json(const std::string& path);

}  // namespace ripsnav
