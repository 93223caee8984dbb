// Scenario files (YAML). Every key, with its default ("-" = required, "B" = from the built-in
// map's frame, maps/generators.hpp, and required for file maps):
//
//   dim: 2                              - 2 or 3; must match the map
//   map:                                - exactly one of builtin / file
//     builtin: thesis-dense             a generator name; with seed (1) and scale (1); the grid
//                                       maps (maps/generators_grid.hpp) take integer widths:
//       rooms: door (3: 3..room-1), room (40: 4..200, pitch of a room incl. one wall)
//       maze:  corridor (3: 3..100), hall (40: 1..200, least side of the start/goal halls)
//     file: den520d.map                 relative to the scenario file's folder; the format comes
//                                       from `format` or the extension:
//       movingai (.map):  resolution (1), origin ([0, 0]: the map's lower-left corner)
//       ros (.yaml/.yml): scale (1: multiplies every coordinate), unknown (occupied | free)
//       mesh (.off/.obj/.stl): bounds {min: [x,y,z], max: [x,y,z]} (default: mesh box + 25%)
//       octomap (.bt):    bounds {min, max} (default: the box of the octree's known voxels),
//                         unknown (occupied | free); dim 3 (maps/octomap.hpp)
//       world (.json):    world.json written by ripsnav (maps/world_json.hpp); no options
//   radius: 10                          B  R, communication = sensing radius, > 0
//   delta: 1.5                          max(r, 0.15 R); r <= delta < R/2
//   robots:                             -  exactly one of count / positions
//     count: 35                         1..1e6 robots placed at random around `start`
//     positions: team.csv               robot positions (maps/points_csv.hpp), relative path
//     radius: 1.0                       B  r, the body radius, > 0
//     start: [0, 0]                     B  centre of the start region (count only)
//     seed: 1                           placement seed (count only)
//     density: 8                        mean neighbours within R at placement (count only):
//                                       the start disk/ball holds count * (ball of R) / density;
//                                       at most half the densest packing of radius-r bodies
//     max_speed: 1.0                    longest move per step, > 0
//   goal:
//     position: [150, 250]              B
//     radius: auto                      > 0, or auto (auto_goal_radius below)
//     region: auto                      geodesic | ball | auto: "inside the goal" means a
//                                       geodesic distance (for a body of radius r) or a straight
//                                       distance to the goal of at most `radius`; auto is
//                                       geodesic with the geodesic heuristic and ball with the
//                                       euclidean one (geodesic needs the geodesic heuristic)
//   heuristic: geodesic                 geodesic | euclidean
//   mode: centralized                   centralized | decentralized
//   max_steps: 5000                     1..1e8
//   planner:
//     tail: deepest                     deepest | naive
//     eta: 1e-6                         in (0, 1)
//     max_candidates: 64                1..1e5
//     retry_candidates: 2048            0..1e5: a step that would be a fixed point while a
//                                       candidate kind stopped at max_candidates searches it
//                                       again with this cap (<= max_candidates: never)
//     passage: true                     true | false: a would-be fixed point also tries points
//                                       on each robot's geodesic descent path within R - delta
//     passage_relay: true               true | false: in that pass a node may touch sensing
//                                       segments whose two ends both sense it (false: never)
//     pushes: auto                      auto | 1..1e5: pushes per step (auto: no cap beyond the
//                                       candidate cap; resolved to 1 in decentralized and DDS mode)
//     motion: concurrent                concurrent | sequential: the robots of a step move
//                                       together on the timed schedule, or one after another
//     later_cap: push                   push | component: a later push stops at
//                                       max_candidates tree searches in all, or in each motion
//                                       component of the unmoved robots
//   events:                             [] ; a list of one-key maps, steps in 0..max_steps:
//     - fail: {step: 10, robots: [3, 4]}         or {step, count}: that many random robots
//     - insert: {step: 20, positions: [[x, y]]}  or {step, count}: placed by the simulator
//     - goal: {step: 30, position: [x, y]}
//
// Errors (unknown or duplicate keys, wrong types, out-of-range values, missing keys, invalid
// YAML, more than one document) are InputError "FILE:LINE:COL: message" pointing at the
// offending node (yaml-cpp marks + 1); a missing key points at its parent mapping. Numbers must
// be plain (unquoted) scalars; integers must be integer literals.
// Paths are stored resolved: absolute and lexically normal, so resolved_yaml() reparses to an
// equal Scenario from anywhere.
#pragma once
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "geometry/world.hpp"
#include "maps/generators.hpp"
#include "maps/input_error.hpp"

namespace ripsnav {

enum class MapSource : std::uint8_t { Builtin, MovingAi, Ros, Mesh, WorldJson, OctoMap };
enum class UnknownCells : std::uint8_t { Occupied, Free };
enum class Heuristic : std::uint8_t { Geodesic, Euclidean };
enum class PlannerMode : std::uint8_t { Centralized, Decentralized };
enum class TailRule : std::uint8_t { Deepest, Naive };
enum class MotionMode : std::uint8_t { Concurrent, Sequential };
enum class GoalRegion : std::uint8_t { Geodesic, Ball };

inline constexpr std::int64_t kMaxScenarioRobots = 1'000'000;
inline constexpr std::int64_t kMaxScenarioSteps = 100'000'000;
inline constexpr std::size_t kMaxScenarioBytes = std::size_t{1} << 24;  // 16 MiB

struct MapSpec {
  MapSource source = MapSource::Builtin;
  std::string builtin;                   // Builtin: generator name
  std::uint64_t seed = 1;                // Builtin
  double scale = 1.0;                    // Builtin: world scale; Ros: coordinate factor
  std::int64_t door = 3;                 // Builtin rooms
  std::int64_t room = 40;                // Builtin rooms
  std::int64_t corridor = 3;             // Builtin maze
  std::int64_t hall = 40;                // Builtin maze
  std::string file;                      // files: resolved path
  double resolution = 1.0;               // MovingAi
  std::vector<double> origin{0.0, 0.0};  // MovingAi
  std::vector<double> bounds_min;        // Mesh, OctoMap: empty = the loader's default
  std::vector<double> bounds_max;
  UnknownCells unknown = UnknownCells::Occupied;  // Ros, OctoMap
  bool operator==(const MapSpec&) const = default;
};

struct RobotsSpec {
  std::int64_t count = 0;     // > 0 exactly when positions is empty
  std::string positions;      // resolved CSV path
  double radius = 1.0;        // r
  std::vector<double> start;  // dim coordinates (count only; empty with positions)
  std::uint64_t seed = 1;
  double density = 8.0;
  double max_speed = 1.0;
  bool operator==(const RobotsSpec&) const = default;
};

struct GoalSpec {
  std::vector<double> position;  // dim coordinates
  std::optional<double> radius;  // nullopt = auto
  std::optional<GoalRegion> region;  // nullopt = auto (by the heuristic: goal_region())
  bool operator==(const GoalSpec&) const = default;
};

struct PlannerSpec {
  TailRule tail = TailRule::Deepest;
  double eta = 1e-6;
  std::int64_t max_candidates = 64;
  std::int64_t retry_candidates = 2048;
  bool passage = true;
  bool passage_relay = true;
  std::int64_t pushes = 0;  // 0 = auto
  MotionMode motion = MotionMode::Concurrent;
  bool later_cap_per_component = false;  // later_cap: component
  bool operator==(const PlannerSpec&) const = default;
};

struct FailEvent {
  std::int64_t step = 0;
  std::vector<std::int64_t> robots;  // ids (unique, >= 0); empty when count > 0
  std::int64_t count = 0;
  bool operator==(const FailEvent&) const = default;
};
struct InsertEvent {
  std::int64_t step = 0;
  std::vector<std::vector<double>> positions;  // each dim coordinates; empty when count > 0
  std::int64_t count = 0;
  bool operator==(const InsertEvent&) const = default;
};
struct GoalEvent {
  std::int64_t step = 0;
  std::vector<double> position;
  bool operator==(const GoalEvent&) const = default;
};
using ScenarioEvent = std::variant<FailEvent, InsertEvent, GoalEvent>;

// Where some values were written (1-based line, column), for errors found after parsing, e.g. a
// start outside the free space. Not part of the scenario's value: always compares equal.
struct KeyMarks {
  std::vector<std::pair<std::string, std::array<int, 2>>> at;
  bool operator==(const KeyMarks&) const { return true; }
};

struct Scenario {
  std::string file;  // the name errors use (path or label as given)
  int dim = 2;
  MapSpec map;
  double radius = 10.0;  // R
  double delta = 1.5;
  RobotsSpec robots;
  GoalSpec goal;
  Heuristic heuristic = Heuristic::Geodesic;
  PlannerMode mode = PlannerMode::Centralized;
  std::int64_t max_steps = 5000;
  PlannerSpec planner;
  std::vector<ScenarioEvent> events;
  KeyMarks marks;  // every key written ("robots.start"), and "events[i]"
  bool operator==(const Scenario&) const = default;
};

// Reads and parses; `path` names errors and anchors relative paths. Throws InputError.
Scenario load_scenario(const std::string& path);
// Parses text (the fuzzing entry point; touches no file). Relative paths are resolved against
// the folder of `name` (the current folder when it has none).
Scenario parse_scenario(std::string_view text, const std::string& name);

// The built-in thesis-dense preset with 35 robots (what `ripsnav run` runs without a scenario).
Scenario default_scenario();
// The rules between the mode and the other keys, for the scenario's mode or one set over it
// (--mode, the bindings' mode=): tail: naive (the Fig. 4.4 counterexample) exists only in mode
// centralized. InputError at planner.tail.
void check_mode(const Scenario& s);

// The scenario as YAML with every default filled in; parse_scenario() of it gives back an equal
// Scenario (given the same name).
std::string resolved_yaml(const Scenario& s);

// Goal region radius: the explicit one, or for auto the radius of a disk (ball) holding n robots
// at lattice spacing R - delta (hexagonal in 2D, tetrahedral/fcc in 3D) plus one spacing.
double auto_goal_radius(int dim, std::int64_t n, double R, double delta);
double goal_radius(const Scenario& s, std::int64_t n);
// The goal region in effect: the explicit one, else geodesic with the geodesic heuristic.
GoalRegion goal_region(const Scenario& s);

// The generator definition of a built-in map spec.
GeneratorDef generator_def(const MapSpec& m);

// The world of the scenario's map: a built-in generator, or the file through maps/movingai.hpp,
// maps/ros_map.hpp, maps/mesh.hpp, maps/world_json.hpp, maps/octomap.hpp. Errors in a map file
// are InputError on that file; a dimension mismatch (world.json) names the scenario's `dim`.
struct ScenarioWorld {
  std::variant<World2, World3> world;
  std::vector<std::string> warnings;  // from the loaders
  int generator_attempts = 0;         // built-in maps: attempts used
};
ScenarioWorld load_world(const Scenario& s);

// The format of a map file by its extension (case-insensitive): .map movingai, .yaml/.yml ros,
// .off/.obj/.stl mesh, .json world, .bt octomap; nullopt for anything else.
std::optional<MapSource> map_source_of_file(std::string_view file);

// The robots of a `positions` scenario, checked against `dim`. Throws InputError.
std::vector<std::vector<double>> load_robot_positions(const Scenario& s);

// Checks the scenario against its world: the start (count) and every robot position, the goal
// and event positions lie in the free space (exact World::in_free_space). Throws InputError
// "SCENARIO:LINE:COL: ..." at the offending key.
void check_against_world(const Scenario& s, const ScenarioWorld& w);

// InputError at the mark of `key`, else of its closest written parent ("robots.start" ->
// "robots"), else naming the file only.
InputError scenario_error(const Scenario& s, std::string_view key, const std::string& message);

const char* to_string(MapSource v);
const char* to_string(UnknownCells v);
const char* to_string(Heuristic v);
const char* to_string(PlannerMode v);
const char* to_string(TailRule v);
const char* to_string(MotionMode v);
const char* to_string(GoalRegion v);

}  // namespace ripsnav
