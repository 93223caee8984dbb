// 3D obstacle meshes: OFF, Wavefront OBJ, STL (ASCII and binary), chosen by file extension.
//
// OFF:  "OFF" (also COFF/NOFF/CNOFF: extra per-vertex values are ignored), then
//       "nv nf ne", nv vertex lines "x y z ...", nf face lines "n i0 .. i(n-1) [colour]".
//       '#' starts a comment.
// OBJ:  "v x y z [w]" and "f a b c ..." with references i, i/t, i//n or i/t/n; negative
//       references count back from the last vertex defined so far; a reference must name a
//       vertex defined before the face. vt/vn/vp/o/g/s/usemtl/mtllib/l/p are ignored; other
//       statements are ignored with one warning each.
// STL:  binary when the file size is exactly 84 + 50 n (n = the count at byte 80), even if the
//       80-byte header starts with "solid"; otherwise ASCII ("solid", facets of "outer loop",
//       3 "vertex x y z", "endloop", "endfacet", "endsolid"; several solids may follow).
// Polygons are fan-triangulated (v0, vi, vi+1). Zero-area triangles are dropped and counted.
// Limits, checked before allocating: at most kMaxMeshVertices vertices, kMaxMeshFacets facets
// (after triangulation) and kMaxPolygonVertices per polygon.
//
// The world: triangles grouped into components with closedness decided by World3::create
// (every edge shared by exactly two triangles after merging equal vertices). Open components
// produce a warning naming the file. Bounds: MeshOptions::bounds, else the mesh's box grown by
// relative_margin times its largest extent on every side.
#pragma once
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "geometry/world.hpp"

namespace ripsnav {

inline constexpr std::size_t kMaxMeshVertices = std::size_t{1} << 24;
inline constexpr std::size_t kMaxMeshFacets = std::size_t{1} << 24;
inline constexpr std::size_t kMaxPolygonVertices = 1024;

enum class MeshFormat : std::uint8_t { Off, Obj, StlAscii, StlBinary };

struct MeshOptions {
  std::optional<Aabb3> bounds;    // world bounds; default: mesh box plus margin
  double relative_margin = 0.25;  // >= 0, times the largest extent of the mesh box
};

// The raw triangles of a file (degenerate ones already removed).
struct MeshSoup {
  MeshFormat format = MeshFormat::Off;
  std::vector<Triangle3> triangles;
  std::size_t facets_read = 0;  // triangles before dropping degenerate ones
  std::size_t degenerate_dropped = 0;
  std::vector<std::string> warnings;
};

struct MeshWorld {
  World3 world;
  MeshFormat format = MeshFormat::Off;
  std::size_t facets_read = 0;
  std::size_t degenerate_dropped = 0;
  std::size_t open_components = 0;
  std::vector<std::string> warnings;
};

MeshSoup parse_off(std::string_view text, const std::string& file_label);
MeshSoup parse_obj(std::string_view text, const std::string& file_label);
MeshSoup parse_stl(std::string_view bytes, const std::string& file_label);

// By extension (.off, .obj, .stl; case-insensitive); anything else is an InputError.
MeshSoup read_mesh(const std::string& path);

// Soup -> world (bounds, components, warnings). Throws InputError naming `file_label`.
MeshWorld mesh_to_world(MeshSoup soup, const std::string& file_label,
                        const MeshOptions& options = {});
MeshWorld load_mesh(const std::string& path, const MeshOptions& options = {});

}  // namespace ripsnav
