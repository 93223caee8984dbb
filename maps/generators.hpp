// Built-in, seeded worlds. The 2D maps follow the thesis, Ch. 6: start (0,0), goal (150,250),
// R = 10, robot radius r = 1; the 3D maps use start (0,0,0), goal (60,60,60), R = 10, r = 1.
//
// Layout at scale s = 1 (every length below is multiplied by s, except obstacle sizes):
//   2D bounds [-30,180] x [-30,280]; start clear disk radius 20, goal clear disk radius 10.
//   thesis-free    no obstacles.
//   thesis-sparse  random rectangles, sides 4..16, 10% of the bounds' area.
//   thesis-dense   30% of the area: a wall y in [122,128] across the whole width with
//                  max(1, round(s)) corridors 5 wide (2.5 robot diameters, 6 long), a 16x4 bar
//                  2 units outside the goal clear disk on the start side, and random rectangles
//                  (sides 4..20) that keep 10 units away from every corridor mouth.
//   3D bounds [-20,80]^3; start clear ball radius 15, goal clear ball radius 10.
//   3d-free        no obstacles.
//   3d-sparse      random boxes, sides 3..10, 10% of the volume.
//   3d-window      a slab z in [28,32] across the whole bounds with one 6x6 square opening
//                  (3 robot diameters); nothing else (about 4% of the volume at s = 1, less
//                  at larger s since the slab keeps its thickness).
//   3d-dense       the 3d-window slab plus random boxes (sides 3..10), 30% of the volume.
//   rooms, maze    grid maps with walls one cell thick (maps/generators_grid.hpp): a grid of
//                  square rooms with one door per wall, and a perfect maze with start and goal
//                  halls; their own frame (start in the lower-left room, goal in the upper-right
//                  one), not controlled by the fraction checks below.
// All obstacle corners are integers (the bounds are s times the above, rounded), so the
// occupied fraction is measured exactly (union of boxes within the bounds).
//
// Randomness: geometry/rng.hpp (SplitMix64, explicit integer mappings), attempt k draws from
// Rng(Rng::mix(seed, k)); identical on every platform. Each attempt is checked with
// maps/free_space.hpp and retried (at most kMaxAttempts) until:
//   * the occupied fraction is within +-2 percentage points of the target;
//   * start and goal are surely connected for a body of radius r (grid erosion by r);
//   * thesis-dense / 3d-window / 3d-dense: possibly_connected at erosion 4r is Disconnected
//     (the narrow passages are the only way, and narrower than 8r).
#pragma once
#include <cstdint>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
#include <variant>
#include <vector>

#include "geometry/types.hpp"
#include "geometry/world.hpp"

namespace ripsnav {

inline constexpr int kMaxGeneratorAttempts = 32;
inline constexpr double kMinGeneratorScale = 0.5;
inline constexpr double kMaxGeneratorScale2 = 10.0;  // 2D: up to ~10,000 robots
inline constexpr double kMaxGeneratorScale3 = 2.0;   // 3D: grid check budget (cell <= 0.5)

struct GeneratorDef {
  std::string name = "thesis-free";
  std::uint64_t seed = 1;
  double scale = 1.0;
  // Grid maps only (maps/generators_grid.hpp), in cells = world units:
  int door = 3;      // rooms: door width (3r)
  int room = 40;     // rooms: room pitch, free cells + one wall
  int corridor = 3;  // maze: corridor width (3r)
  int hall = 40;     // maze: least side of the start/goal halls (rounded up to whole cells)
};

// Static facts of a built-in map (no generation needed).
struct BuiltinInfo {
  std::string_view name;
  int dim = 2;
  double target_fraction = 0.0;     // occupied fraction aimed at (nominal when not controlled)
  bool narrow_passage = false;      // has a passage cut at erosion 4r
  bool controlled_fraction = true;  // random fill holds target_fraction +-2pp at every scale
  double max_scale = kMaxGeneratorScale2;
};

// Every built-in map in a fixed order.
std::span<const BuiltinInfo> builtin_maps();
std::optional<BuiltinInfo> find_builtin(std::string_view name);

// Start/goal/R/r of a built-in map at a scale (what generate() would report).
struct BuiltinFrame {
  std::vector<double> start;  // dim coordinates
  std::vector<double> goal;
  double R = 10.0;
  double r = 1.0;
  double start_clear = 0.0;  // no obstacle (nor, for grid maps, the bounds) this close to start
};
// (Grid maps: at the default door/room/corridor/hall.)
BuiltinFrame builtin_frame(const BuiltinInfo& info, double scale);
// The frame of a definition: differs from the above only for grid maps, whose start and goal
// depend on the room or hall size.
BuiltinFrame builtin_frame(const GeneratorDef& def);

enum class GeneratorIssue : std::uint8_t {
  UnknownName,
  BadScale,      // not finite or outside [kMinGeneratorScale, max_scale of the map]
  BadOption,     // a grid map's door/room/corridor/hall out of range
  ChecksFailed,  // no attempt passed the checks
};

struct GeneratorError : std::runtime_error {
  GeneratorError(GeneratorIssue issue_, const std::string& what)
      : std::runtime_error(what), issue(issue_) {}
  GeneratorIssue issue;
};

template <int D>
struct Generated {
  WorldOf<D> world;
  Vec<D> start;
  Vec<D> goal;
  double R = 10.0;
  double r = 1.0;
  double start_clear_radius = 0.0;  // no obstacle meets this ball around start
  double goal_clear_radius = 0.0;
  double occupied_fraction = 0.0;  // exact union measure / bounds measure
  // The obstacles as boxes (their union is the world's obstacle set; 3D slabs with openings are
  // listed as the boxes they decompose into).
  std::vector<Aabb<D>> boxes;
  int attempts = 1;  // attempts used (1 = the first passed)
};

using GeneratedMap = std::variant<Generated<2>, Generated<3>>;

// Throws GeneratorError.
GeneratedMap generate(const GeneratorDef& def);
Generated<2> generate2(const GeneratorDef& def);
Generated<3> generate3(const GeneratorDef& def);

}  // namespace ripsnav
