// ROS map_server maps (YAML metadata + PGM image) with nav2 semantics:
//   image: map.pgm              required; relative paths are relative to the YAML file's folder
//   resolution: 0.05            required, > 0 (metres per cell)
//   origin: [x, y, yaw]         required; pose of the lower-left corner of the lower-left cell
//   negate: 0                   required (0, 1, true or false)
//   occupied_thresh: 0.65       required; 0 <= free_thresh < occupied_thresh <= 1
//   free_thresh: 0.196          required
//   mode: trinary               optional: trinary (default), scale or raw
// Unknown keys are ignored with a warning. Only PGM images are read (P5 with maxval < 256 or
// 16-bit big-endian maxval >= 256, and ASCII P2); shade = value / maxval.
//
// Decoding follows nav2_map_server's loadMapFromFile: occ = negate ? shade : 1 - shade;
//   trinary: 100 if occ > occupied_thresh, 0 if occ < free_thresh, else -1;
//   scale:   the same, but in between rint(100 (occ - free) / (occupied - free));
//   raw:     round(255 shade) when it is in [0, 100], else -1.
// Image row 0 is the top of the map; the grid is stored like nav2's OccupancyGrid (row 0 bottom).
//
// The world: bounds are the map rectangle at origin; obstacle cells (value >= obstacle_min, and
// -1 unless unknown_is_free) merged into rectangles. A non-zero yaw is refused: a rotated map
// does not fit an axis-aligned world.
#pragma once
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "geometry/types.hpp"
#include "geometry/world.hpp"

namespace ripsnav {

enum class RosMapMode : std::uint8_t { Trinary, Scale, Raw };

struct RosMapMeta {
  std::string image;       // as written in the YAML
  std::string image_path;  // resolved against the YAML's folder
  double resolution = 0.0;
  Vec2 origin = Vec2::Zero();
  double yaw = 0.0;
  bool negate = false;
  double occupied_thresh = 0.0;
  double free_thresh = 0.0;
  RosMapMode mode = RosMapMode::Trinary;
  int image_line = 0;  // 1-based YAML lines, for error messages
  int origin_line = 0;
};

struct GrayImage {
  int width = 0;
  int height = 0;
  int maxval = 0;
  std::vector<std::uint16_t> pixels;  // pixels[row * width + col], row 0 = top
};

// nav2 OccupancyGrid values.
inline constexpr std::int8_t kCellFree = 0;
inline constexpr std::int8_t kCellOccupied = 100;
inline constexpr std::int8_t kCellUnknown = -1;

struct OccupancyGrid {
  int width = 0;
  int height = 0;
  double resolution = 0.0;
  Vec2 origin = Vec2::Zero();
  double yaw = 0.0;
  std::vector<std::int8_t> data;  // data[y * width + x], y = 0 is the bottom row (nav2 order)
  std::int8_t at(int x, int y) const { return data[static_cast<std::size_t>(y) * width + x]; }
};

struct RosMapOptions {
  bool unknown_is_free = false;               // treat -1 cells as free instead of obstacle
  int obstacle_min = kCellOccupied;           // cells with a value >= this are obstacles (1..100)
  std::optional<std::string> image_override;  // read this image instead of the YAML's `image`
};

struct RosMap {
  std::string yaml_path;
  RosMapMeta meta;
  OccupancyGrid grid;
  std::vector<std::string> warnings;
};

struct RosWorld {
  World2 world;
  std::size_t rectangles = 0;
  std::int64_t blocked_cells = 0;
};

// YAML text -> metadata. `base_dir` resolves a relative image path. Throws InputError.
RosMapMeta parse_ros_map_yaml(std::string_view text, const std::string& file_label,
                              const std::string& base_dir, std::vector<std::string>* warnings);

GrayImage parse_pgm(std::string_view bytes, const std::string& file_label);
GrayImage read_pgm(const std::string& path);

OccupancyGrid decode_occupancy(const GrayImage& image, const RosMapMeta& meta);

// YAML + image -> grid (any yaw is accepted here).
RosMap load_ros_map(const std::string& yaml_path, const RosMapOptions& options = {});

// Grid -> world; throws InputError naming the YAML's origin line when yaw != 0.
RosWorld ros_map_to_world(const RosMap& map, const RosMapOptions& options = {});

}  // namespace ripsnav
