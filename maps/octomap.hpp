// OctoMap binary octrees (.bt, as written by octomap::OcTree::writeBinary) as 3D worlds.
//
// File: a text header, then the tree's nodes depth first.
//   # Octomap OcTree binary file     first line (a prefix match, as OctoMap reads it)
//   # ...                            comment lines
//   id OcTree                        required (any id is read, others with a warning: every
//                                    occupancy octree writes the same binary encoding)
//   size 532566                      required: the node count, root included, 1..kMaxOctoMapNodes
//   res 0.08                         required: the voxel edge, in (0, kMaxOctoMapResolution]
//   data                             the binary data start after this line
// Unknown header keywords are skipped (line and all) with a warning, like OctoMap does.
// Binary data: per node 2 bytes, 2 bits per child (children 0-3 in the first byte, 4-7 in the
// second; child i at bits 2i, 2i+1): 10 free leaf, 01 occupied leaf, 11 inner, 00 unknown
// (OctoMap's notation, bit 2i first); the nodes of inner children follow depth first.
// The whole stream is checked here before OctoMap reads it (OctoMap checks neither the end of
// the data nor the depth limit): truncated data, an inner node at the depth limit (16) or a
// node count other than `size` is an InputError naming the file. Bytes after the tree are
// ignored with a warning. OctoMap's OcTree::readBinaryData then builds the tree.
//
// Voxels: the finest voxel with index i spans [i res, (i + 1) res] on each axis (OctoMap key
// i + 32768); a leaf at depth d covers 2^(16-d) voxels per axis.
//
// The world:
//   bounds   OctoMapOptions::bounds, else the box of all known leaves (free and occupied: the
//            box getMetricMin/Max report, exact on the voxel grid).
//   grid     every finest voxel that meets the bounds; with unknown_is_free only those within
//            the box of the occupied leaves. At most max_voxels (kMaxOctoMapVoxels) voxels,
//            checked before anything is allocated: a larger grid is an InputError suggesting
//            smaller bounds.
//   blocked  grid voxels of occupied leaves, and unknown voxels (no leaf, also outside the
//            octree's key range) unless unknown_is_free (the ROS loader's policy).
//   boxes    the blocked voxels merged greedily into disjoint boxes (merge_voxels), each a
//            closed 12-triangle mesh grown by res / 2^20 on every side: touching boxes would
//            otherwise share vertices, and World3 fuses vertex-sharing meshes into one
//            non-manifold (open) component. The obstacle set is the union of the blocked voxels
//            grown by that margin (a few nanometres at res 0.08 m).
// A warning says so when more than half of the grid is unknown and counted as obstacle.
#pragma once
#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "geometry/world.hpp"

namespace ripsnav {

inline constexpr std::size_t kMaxOctoMapBytes = std::size_t{1} << 26;      // 64 MiB
inline constexpr std::uint64_t kMaxOctoMapNodes = std::uint64_t{1} << 24;  // ~0.5 GB in OctoMap
inline constexpr std::int64_t kMaxOctoMapVoxels = std::int64_t{1} << 26;   // 64 MiB of grid
inline constexpr double kMaxOctoMapResolution = 1e6;
inline constexpr int kOctoMapDepth = 16;

struct OctoMapOptions {
  std::optional<Aabb3> bounds;  // world bounds; default: the box of the known leaves
  bool unknown_is_free = false;
  std::int64_t max_voxels = kMaxOctoMapVoxels;  // limit on the grid (tests, fuzzing)
};

struct OctoMapHeader {
  std::string id;
  std::uint64_t size = 0;
  double resolution = 0.0;
  std::size_t data_offset = 0;  // first byte of the binary data
  std::vector<std::string> warnings;
};

// Half-open voxel index ranges [lo, hi) per axis.
struct VoxelBox {
  std::array<std::int64_t, 3> lo{};
  std::array<std::int64_t, 3> hi{};
  std::int64_t volume() const { return (hi[0] - lo[0]) * (hi[1] - lo[1]) * (hi[2] - lo[2]); }
  bool operator==(const VoxelBox&) const = default;
};

struct OctoMapWorld {
  World3 world;
  double resolution = 0.0;
  std::uint64_t nodes = 0;
  std::int64_t occupied_leaves = 0;
  std::int64_t free_leaves = 0;
  std::array<std::int64_t, 3> grid_lo{};  // the grid's voxel index range
  std::array<std::int64_t, 3> grid_hi{};
  std::int64_t occupied_voxels = 0;  // grid voxels by state
  std::int64_t free_voxels = 0;
  std::int64_t unknown_voxels = 0;
  std::vector<VoxelBox> boxes;  // the merged blocked voxels, in merge order
  std::vector<std::string> warnings;
};

// The header; throws InputError "FILE[:LINE]: ..." (not an OctoMap binary file, a .ot file,
// missing or bad keys).
OctoMapHeader parse_octomap_header(std::string_view bytes, const std::string& file_label);

// Greedy, deterministic merge of a voxel grid (cells[(z * ny + y) * nx + x] nonzero = blocked):
// scan z, then y, then x ascending; at each blocked voxel not yet covered grow a box along x as
// far as possible, then along y while the whole row is blocked and uncovered, then along z
// while the whole rectangle is. The boxes (in cell indices) are disjoint and cover exactly the
// blocked cells. `cells` is used as scratch and left all zero.
std::vector<VoxelBox> merge_voxels(const std::array<std::int64_t, 3>& dims,
                                   std::span<std::uint8_t> cells);

// Bytes -> world (the fuzzing entry point; touches no file). Throws InputError naming
// `file_label`.
OctoMapWorld octomap_to_world(std::string_view bytes, const std::string& file_label,
                              const OctoMapOptions& options = {});
// Reads at most kMaxOctoMapBytes.
OctoMapWorld load_octomap(const std::string& path, const OctoMapOptions& options = {});

}  // namespace ripsnav
