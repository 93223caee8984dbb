#include "maps/scenario.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include "maps/input_error.hpp"

namespace ripsnav {
namespace {

namespace fs = std::filesystem;

const std::string kSource = RIPSNAV_SOURCE_DIR;
const std::string kPresets = kSource + "/maps/presets";

// The InputError of parsing `text` as "s.yaml" (fails the test when nothing is thrown).
InputError error_of(const std::string& text) {
  try {
    parse_scenario(text, "s.yaml");
  } catch (const InputError& e) {
    return e;
  }
  ADD_FAILURE() << "no error for:\n" << text;
  return InputError("", "");
}

void expect_error(const std::string& text, int line, int col, const std::string& part) {
  const InputError e = error_of(text);
  EXPECT_EQ(e.file, "s.yaml") << text;
  EXPECT_EQ(e.line, line) << e.what();
  EXPECT_EQ(e.col, col) << e.what();
  EXPECT_NE(e.message.find(part), std::string::npos) << e.what();
}

const std::string kMinimal =
    "dim: 2\n"
    "map: {builtin: thesis-dense}\n"
    "robots: {count: 35}\n";

TEST(Scenario, DefaultsOfABuiltinMap) {
  const Scenario s = parse_scenario(kMinimal, "s.yaml");
  EXPECT_EQ(s.file, "s.yaml");
  EXPECT_EQ(s.dim, 2);
  EXPECT_EQ(s.map.source, MapSource::Builtin);
  EXPECT_EQ(s.map.builtin, "thesis-dense");
  EXPECT_EQ(s.map.seed, 1u);
  EXPECT_EQ(s.map.scale, 1.0);
  EXPECT_EQ(s.radius, 10.0);
  EXPECT_EQ(s.delta, 1.5);
  EXPECT_EQ(s.robots.count, 35);
  EXPECT_TRUE(s.robots.positions.empty());
  EXPECT_EQ(s.robots.radius, 1.0);
  EXPECT_EQ(s.robots.start, (std::vector<double>{0, 0}));
  EXPECT_EQ(s.robots.seed, 1u);
  EXPECT_EQ(s.robots.density, 8.0);
  EXPECT_EQ(s.robots.max_speed, 1.0);
  EXPECT_EQ(s.goal.position, (std::vector<double>{150, 250}));
  EXPECT_FALSE(s.goal.radius.has_value());
  EXPECT_EQ(s.heuristic, Heuristic::Geodesic);
  EXPECT_EQ(s.mode, PlannerMode::Centralized);
  EXPECT_EQ(s.max_steps, 5000);
  EXPECT_EQ(s.planner.tail, TailRule::Deepest);
  EXPECT_EQ(s.planner.eta, 1e-6);
  EXPECT_EQ(s.planner.max_candidates, 64);
  EXPECT_EQ(s.planner.pushes, 0);  // auto
  EXPECT_EQ(s.planner.motion, MotionMode::Concurrent);
  EXPECT_TRUE(s.events.empty());
}

TEST(Scenario, BuiltinFrameFollowsScaleAndDeltaDefaultFollowsR) {
  const Scenario s = parse_scenario(
      "dim: 2\nmap: {builtin: thesis-sparse, seed: 9, scale: 2}\nradius: 20\n"
      "robots: {count: 3}\n",
      "s.yaml");
  EXPECT_EQ(s.map.seed, 9u);
  EXPECT_EQ(s.goal.position, (std::vector<double>{300, 500}));
  EXPECT_EQ(s.delta, 3.0);  // max(r, 0.15 R)
  const Scenario t = parse_scenario(
      "dim: 3\nmap: {builtin: 3d-window}\nrobots: {count: 3, radius: 2}\n", "s.yaml");
  EXPECT_EQ(t.delta, 2.0);
  EXPECT_EQ(t.goal.position, (std::vector<double>{60, 60, 60}));
  EXPECT_EQ(t.robots.start, (std::vector<double>{0, 0, 0}));
}

TEST(Scenario, EveryKeyParsed) {
  const Scenario s = parse_scenario(
      "dim: 2\n"
      "map: {builtin: thesis-dense, seed: 3}\n"
      "radius: 10\n"
      "delta: 2\n"
      "robots: {count: 35, radius: 1.0, start: [1, 2], seed: 18446744073709551615, "
      "max_speed: 0.5, density: 6}\n"
      "goal: {position: [140, 240], radius: 12.5, region: ball}\n"
      "heuristic: euclidean\n"
      "mode: decentralized\n"
      "max_steps: 77\n"
      "planner: {tail: naive, eta: 1e-9, max_candidates: 8, retry_candidates: 0, pushes: 3, motion: sequential,\n"
      "          later_cap: component}\n"
      "events:\n"
      "  - fail: {step: 10, robots: [3, 4]}\n"
      "  - fail: {step: 11, count: 2}\n"
      "  - insert: {step: 20, positions: [[1, 2], [3, 4.5]]}\n"
      "  - insert: {step: 21, count: 5}\n"
      "  - goal: {step: 30, position: [100, 200]}\n",
      "s.yaml");
  EXPECT_EQ(s.map.seed, 3u);
  EXPECT_EQ(s.delta, 2.0);
  EXPECT_EQ(s.robots.seed, 18446744073709551615u);
  EXPECT_EQ(s.robots.start, (std::vector<double>{1, 2}));
  EXPECT_EQ(s.robots.max_speed, 0.5);
  EXPECT_EQ(s.robots.density, 6.0);
  EXPECT_EQ(s.goal.radius, 12.5);
  EXPECT_EQ(s.goal.region, GoalRegion::Ball);
  EXPECT_EQ(s.heuristic, Heuristic::Euclidean);
  EXPECT_EQ(s.mode, PlannerMode::Decentralized);
  EXPECT_EQ(s.max_steps, 77);
  EXPECT_EQ(s.planner.tail, TailRule::Naive);
  EXPECT_EQ(s.planner.eta, 1e-9);
  EXPECT_EQ(s.planner.max_candidates, 8);
  EXPECT_EQ(s.planner.retry_candidates, 0);
  EXPECT_EQ(s.planner.pushes, 3);
  EXPECT_EQ(s.planner.motion, MotionMode::Sequential);
  EXPECT_TRUE(s.planner.later_cap_per_component);
  EXPECT_FALSE(parse_scenario(kMinimal, "s.yaml").planner.later_cap_per_component);
  EXPECT_EQ(parse_scenario(kMinimal + "planner: {pushes: auto}\n", "s.yaml").planner.pushes, 0);
  ASSERT_EQ(s.events.size(), 5u);
  EXPECT_EQ(std::get<FailEvent>(s.events[0]), (FailEvent{10, {3, 4}, 0}));
  EXPECT_EQ(std::get<FailEvent>(s.events[1]), (FailEvent{11, {}, 2}));
  EXPECT_EQ(std::get<InsertEvent>(s.events[2]), (InsertEvent{20, {{1, 2}, {3, 4.5}}, 0}));
  EXPECT_EQ(std::get<InsertEvent>(s.events[3]), (InsertEvent{21, {}, 5}));
  EXPECT_EQ(std::get<GoalEvent>(s.events[4]), (GoalEvent{30, {100, 200}}));
}

// ---- error classes, each at FILE:LINE:COL ----

TEST(ScenarioErrors, UnknownKeys) {
  expect_error("dim: 2\nmapp: {builtin: thesis-dense}\n", 2, 1, "unknown key 'mapp'");
  expect_error(kMinimal + "goal: {position: [1, 2], colour: red}\n", 4, 26,
               "unknown key 'goal.colour'");
  expect_error("dim: 2\nmap: {builtin: thesis-dense, resolution: 2}\nrobots: {count: 3}\n", 2, 30,
               "map.resolution: not an option of a built-in map");
  expect_error(kMinimal + "dim: 3\n", 4, 1, "duplicate key 'dim'");
  expect_error(kMinimal + "events: [{fail: {step: 1, count: 1}, goal: {step: 2}}]\n", 4, 10,
               "expected exactly one of fail, insert, goal");
}

TEST(ScenarioErrors, WrongTypes) {
  expect_error(kMinimal + "radius: abc\n", 4, 9, "radius: expected a finite number, got 'abc'");
  expect_error(kMinimal + "radius: \"10\"\n", 4, 9, "quoted string");
  expect_error(kMinimal + "radius: [10]\n", 4, 9, "got a list");
  expect_error(kMinimal + "radius:\n", 4, 1, "radius: expected a value, got nothing");
  expect_error("dim: 2\nmap: [thesis-dense]\nrobots: {count: 3}\n", 2, 6,
               "map: expected a mapping");
  expect_error("dim: 2\nmap: {builtin: thesis-dense}\nrobots: {count: 3.5}\n", 3, 17,
               "robots.count: expected an integer");
  expect_error(kMinimal + "heuristic: fastest\n", 4, 12, "expected one of geodesic euclidean");
  expect_error(kMinimal + "goal: {position: [1, 2, 3]}\n", 4, 18,
               "goal.position: expected a list of 2 numbers");
  expect_error("- 1\n- 2\n", 1, 1, "scenario: expected a mapping");
  expect_error(kMinimal + "radius: .inf\n", 4, 9, "finite number");
}

TEST(ScenarioErrors, OutOfRange) {
  expect_error("dim: 4\nmap: {builtin: thesis-dense}\nrobots: {count: 3}\n", 1, 6,
               "dim: expected an integer in [2, 3]");
  expect_error("dim: 2\nmap: {builtin: thesis-dense}\nrobots: {count: 0}\n", 3, 17,
               "robots.count: expected an integer in [1, 1000000]");
  expect_error(kMinimal + "planner: {eta: 2}\n", 4, 16, "planner.eta: expected a number in (0, 1)");
  expect_error("dim: 2\nmap: {builtin: thesis-dense, scale: 20}\nrobots: {count: 3}\n", 2, 37,
               "map.scale: expected a number in [0.5, 10]");
  expect_error(kMinimal + "radius: -1\n", 4, 9, "radius: expected a number in (0, 1e9]");
  expect_error(kMinimal + "max_steps: 10\nevents: [{goal: {step: 11, position: [1, 2]}}]\n", 5, 24,
               "events[0].goal.step: expected an integer in [0, 10]");
  expect_error(kMinimal + "events: [{fail: {step: 1, robots: [2, 2]}}]\n", 4, 39,
               "robot 2 is listed twice");
  expect_error("dim: 2\nmap: {builtin: thesis-dense}\nrobots: {count: 3, density: 100}\n", 3, 29,
               "robots.density: expected a number in (0, 45.3");
  expect_error("dim: 2\nmap: {builtin: thesis-dense}\nrobots: {count: 3, seed: -1}\n", 3, 26,
               "robots.seed: expected an integer in [0, 18446744073709551615]");
  for (const char* bad : {"0", "1.5", "many", "[2]", "\"auto\""})
    expect_error(kMinimal + "planner: {pushes: " + bad + "}\n", 4, 19,
                 "planner.pushes: expected auto or an integer in [1, 100000], got ");
  expect_error(kMinimal + "planner: {motion: together}\n", 4, 19,
               "planner.motion: expected one of concurrent sequential, got 'together'");
  expect_error(kMinimal + "planner: {later_cap: step}\n", 4, 22,
               "planner.later_cap: expected one of push component, got 'step'");
}

TEST(ScenarioErrors, DeltaBelowRobotRadiusOrAboveHalfR) {
  expect_error("dim: 2\nmap: {builtin: thesis-dense}\ndelta: 1.5\nrobots: {count: 3, radius: 2}\n",
               3, 8, "delta: expected a number in [r, R/2) = [2, 5), got '1.5'");
  expect_error(kMinimal + "delta: 5\n", 4, 8, "delta: expected a number in [r, R/2) = [1, 5)");
  // Default delta impossible: r >= R/2.
  expect_error("dim: 2\nmap: {builtin: thesis-dense}\nradius: 2\nrobots: {count: 3, density: 1}\n",
               4, 9, "delta: the default max(r, 0.15 R) = 1 is not in [r, R/2) = [1, 1)");
}

TEST(ScenarioErrors, MissingRequiredKeys) {
  expect_error("map: {builtin: thesis-dense}\nrobots: {count: 3}\n", 1, 1,
               "scenario: missing required key 'dim'");
  expect_error("dim: 2\nrobots: {count: 3}\n", 1, 1, "missing required key 'map'");
  expect_error("dim: 2\nmap: {builtin: thesis-dense}\n", 1, 1, "missing required key 'robots'");
  expect_error("dim: 2\nmap: {builtin: thesis-dense}\nrobots: {seed: 3}\n", 3, 9,
               "robots: expected exactly one of 'count' or 'positions', got neither");
  const std::string file_map =
      "dim: 2\nmap: {file: a.map}\nradius: 10\nrobots: {count: 3, radius: 1, start: [0, 0]}\n";
  expect_error("dim: 2\nmap: {file: a.map}\nrobots: {count: 3, radius: 1, start: [0, 0]}\n", 1, 1,
               "missing required key 'radius' (file maps have no default radius)");
  expect_error("dim: 2\nmap: {file: a.map}\nradius: 10\nrobots: {count: 3, start: [0, 0]}\n", 4, 9,
               "robots: missing required key 'radius'");
  expect_error("dim: 2\nmap: {file: a.map}\nradius: 10\nrobots: {count: 3, radius: 1}\n", 4, 9,
               "robots: missing required key 'start'");
  expect_error(file_map, 1, 1, "missing required key 'goal'");
  expect_error(file_map + "goal: {radius: 3}\n", 5, 7, "goal: missing required key 'position'");
  expect_error(kMinimal + "events: [{fail: {count: 1}}]\n", 4, 17,
               "events[0].fail: missing required key 'step'");
  expect_error("dim: 3\nmap: {file: w.off, bounds: {min: [0, 0, 0]}}\nradius: 1\n", 2, 28,
               "map.bounds: missing required key 'max'");
}

TEST(ScenarioErrors, MapChoicesAndDimensions) {
  expect_error("dim: 2\nmap: {builtin: thesis-medium}\nrobots: {count: 3}\n", 2, 16,
               "map.builtin: expected a 2D built-in map (thesis-free, thesis-sparse, "
               "thesis-dense, rooms, maze), got 'thesis-medium'");
  expect_error("dim: 2\nmap: {builtin: 3d-window}\nrobots: {count: 3}\n", 2, 16, "a 3D map");
  expect_error("dim: 2\nmap: {builtin: a, file: b.map}\nrobots: {count: 3}\n", 2, 6,
               "exactly one of 'builtin' or 'file', got both");
  expect_error("dim: 2\nmap: {file: den.png}\n", 2, 13, "cannot tell the format of 'den.png'");
  expect_error("dim: 3\nmap: {file: den.map}\n", 1, 6, "dim: expected 2 for a movingai map");
  expect_error("dim: 2\nmap: {file: wall.stl}\n", 1, 6, "dim: expected 3 for a mesh map");
  expect_error("dim: 2\nmap: {file: x.yaml, resolution: 1}\n", 2, 21,
               "map.resolution: not an option of a ros map");
  expect_error("dim: 2\nmap: {file: x.yaml, unknown: maybe}\n", 2, 30,
               "map.unknown: expected one of occupied free");
  expect_error("dim: 3\nmap: {file: w.off, bounds: {min: [0, 0, 0], max: [1, 0, 1]}}\n", 2, 50,
               "expected min < max on every axis, got 0 >= 0 on axis y");
  expect_error("dim: 2\nrobots: {positions: p.csv, start: [0, 0]}\nmap: {builtin: thesis-free}\n",
               2, 28, "robots.start: applies only with robots.count");
}

TEST(ScenarioErrors, InvalidYamlAndEmptyInput) {
  const InputError e = error_of("dim: [2\n");
  EXPECT_GT(e.line, 0);
  EXPECT_GT(e.col, 0);
  EXPECT_NE(e.message.find("invalid YAML"), std::string::npos);
  expect_error("", 1, 1, "empty file");
  expect_error("# nothing\n", 1, 1, "empty file");
  expect_error(kMinimal + "---\ndim: 3\n", 4, 1, "expected one YAML document");
  // yaml-cpp 0.7 would loop forever on these in LoadAll.
  expect_error(",dim: 2\n", 1, 1, "unexpected ','");
  expect_error("{dim: 2},\n", 1, 9, "unexpected ','");
}

TEST(ScenarioErrors, OneLineWithLocation) {
  const InputError e = error_of(kMinimal + "radius: abc\n");
  EXPECT_STREQ(e.what(), "s.yaml:4:9: radius: expected a finite number, got 'abc'");
}

// Seeded byte mutations of valid scenarios: each either parses (and then round-trips) or fails
// with an InputError; nothing else escapes.
TEST(ScenarioErrors, MutatedInputsOnlyEverThrowInputError) {
  const std::vector<std::string> seeds = {
      kMinimal + "events: [{fail: {step: 1, robots: [0]}}, {goal: {step: 2, position: [1, 2]}}]\n",
      "dim: 3\nmap: {file: w.off, bounds: {min: [0, 0, 0], max: [1, 1, 1]}}\nradius: 1\n"
      "robots: {count: 2, radius: 0.1, start: [0.5, 0.5, 0.5]}\ngoal: {position: [1, 1, 1]}\n",
  };
  const std::string alphabet = "{}[]:,-&*!|>'\"#\n 0123456789.eE+abc";
  std::uint64_t state = 12345;
  auto next = [&state]() {
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    return state >> 33;
  };
  int parsed = 0, rejected = 0;
  for (int i = 0; i < 3000; ++i) {
    std::string text = seeds[i % seeds.size()];
    const int edits = 1 + static_cast<int>(next() % 3);
    for (int k = 0; k < edits; ++k) {
      const std::size_t pos = next() % text.size();
      const char c = alphabet[next() % alphabet.size()];
      switch (next() % 3) {
        case 0:
          text[pos] = c;
          break;
        case 1:
          text.insert(pos, 1, c);
          break;
        default:
          text.erase(pos, 1);
          break;
      }
    }
    try {
      const Scenario s = parse_scenario(text, "/tmp/m/s.yaml");
      EXPECT_EQ(parse_scenario(resolved_yaml(s), "/tmp/m/s.yaml"), s) << text;
      ++parsed;
    } catch (const InputError& e) {
      EXPECT_EQ(e.file, "/tmp/m/s.yaml");
      ++rejected;
    }
  }
  EXPECT_GT(parsed, 50);
  EXPECT_GT(rejected, 100);
}

// ---- paths ----

TEST(Scenario, RelativePathsResolveAgainstTheScenarioFolder) {
  const std::string text =
      "dim: 2\nmap: {file: ../data/den520d.map, resolution: 2, origin: [-50, -30]}\n"
      "radius: 10\nrobots: {positions: team.csv, radius: 1}\ngoal: {position: [1, 2]}\n";
  const Scenario s = parse_scenario(text, "/work/x/presets/a.yaml");
  EXPECT_EQ(s.map.file, "/work/x/data/den520d.map");
  EXPECT_EQ(s.map.source, MapSource::MovingAi);
  EXPECT_EQ(s.map.resolution, 2.0);
  EXPECT_EQ(s.map.origin, (std::vector<double>{-50, -30}));
  EXPECT_EQ(s.robots.positions, "/work/x/presets/team.csv");
  EXPECT_EQ(s.robots.count, 0);
  EXPECT_TRUE(s.robots.start.empty());
  // No folder in the name: the current folder.
  const Scenario t = parse_scenario(text, "a.yaml");
  EXPECT_EQ(t.robots.positions, (fs::current_path() / "team.csv").lexically_normal().string());
  // Absolute paths stay.
  const Scenario u = parse_scenario(
      "dim: 3\nmap: {file: /m/Cube.OFF}\nradius: 1\nrobots: {positions: /p.csv, radius: 0.1}\n"
      "goal: {position: [1, 2, 3]}\n",
      "/work/x/a.yaml");
  EXPECT_EQ(u.map.file, "/m/Cube.OFF");
  EXPECT_EQ(u.map.source, MapSource::Mesh);
  EXPECT_TRUE(u.map.bounds_min.empty());
}

TEST(Scenario, ExplicitFormatOverridesTheExtension) {
  const Scenario s = parse_scenario(
      "dim: 2\nmap: {file: saved.txt, format: world}\nradius: 10\n"
      "robots: {count: 2, radius: 1, start: [0, 0]}\ngoal: {position: [1, 1]}\n",
      "/a/s.yaml");
  EXPECT_EQ(s.map.source, MapSource::WorldJson);
  EXPECT_EQ(s.map.file, "/a/saved.txt");
}

// ---- resolved YAML ----

TEST(Scenario, ResolvedYamlRoundTripsToAnEqualScenario) {
  const std::vector<std::string> texts = {
      kMinimal,
      "dim: 2\nmap: {builtin: thesis-sparse, seed: 12345678901234, scale: 1.7}\nradius: 10.25\n"
      "delta: 1.1\nrobots: {count: 9, radius: 0.3, start: [0.1, -0.2], seed: 4, density: 3.3, "
      "max_speed: 0.7}\ngoal: {radius: 7, region: ball}\nheuristic: euclidean\nmode: decentralized\n"
      "max_steps: 12\nplanner: {tail: naive, eta: 3e-7, max_candidates: 5, pushes: 7, "
      "motion: sequential}\n"
      "events: [{fail: {step: 1, robots: [0, 7]}}, {fail: {step: 2, count: 3}}, "
      "{insert: {step: 3, positions: [[0.5, 0.25]]}}, {insert: {step: 4, count: 1}}, "
      "{goal: {step: 5, position: [1e-300, 0.1]}}]\n",
      "dim: 2\nmap: {file: \"dir with space/x \\\"q\\\".map\", resolution: 0.1, origin: [1, 2]}\n"
      "radius: 1\nrobots: {positions: pts.csv, radius: 0.1}\ngoal: {position: [3, 4], region: geodesic}\n",
      "dim: 2\nmap: {file: ros.yml, scale: 2.5, unknown: free}\nradius: 1\n"
      "robots: {count: 1, radius: 0.1, start: [0, 0]}\ngoal: {position: [1, 1]}\n",
      "dim: 3\nmap: {file: w.stl, bounds: {min: [-1, -2, -3], max: [1, 2, 3]}}\nradius: 1\n"
      "robots: {count: 1, radius: 0.1, start: [0, 0, 0]}\ngoal: {position: [1, 1, 1]}\n",
      "dim: 3\nmap: {file: w.json}\nradius: 1\n"
      "robots: {count: 1, radius: 0.1, start: [0, 0, 0]}\ngoal: {position: [1, 1, 1]}\n",
  };
  for (const auto& text : texts) {
    const Scenario s = parse_scenario(text, "/tmp/sc/s.yaml");
    const std::string yaml = resolved_yaml(s);
    const Scenario back = parse_scenario(yaml, "/tmp/sc/s.yaml");
    EXPECT_EQ(back, s) << yaml;
    EXPECT_EQ(resolved_yaml(back), yaml);
  }
}

TEST(Scenario, ResolvedYamlListsEveryKey) {
  const std::string yaml = resolved_yaml(parse_scenario(kMinimal, "s.yaml"));
  for (const char* key :
       {"dim: 2", "builtin: thesis-dense", "seed: 1", "scale: 1", "radius: 10", "delta: 1.5",
        "count: 35", "start: [0, 0]", "density: 8", "max_speed: 1", "position: [150, 250]",
        "radius: auto", "region: auto", "heuristic: geodesic", "mode: centralized", "max_steps: 5000",
        "tail: deepest", "eta: 1e-06", "max_candidates: 64", "retry_candidates: 2048", "passage: true", "pushes: auto",
        "motion: concurrent", "later_cap: push", "events: []"})
    EXPECT_NE(yaml.find(key), std::string::npos) << key << "\n" << yaml;
}

TEST(Scenario, GoalRadius) {
  // 2D: a (sqrt(n sqrt(3)/2 / pi) + 1), a = R - delta.
  EXPECT_NEAR(auto_goal_radius(2, 1, 10, 1.5), 8.5 * 0.525037567904 + 8.5, 1e-9);
  EXPECT_NEAR(auto_goal_radius(2, 100, 10, 1.5), 8.5 * 5.25037567904 + 8.5, 1e-9);
  // 3D: a (cbrt(n / sqrt 2 * 3 / (4 pi)) + 1).
  EXPECT_NEAR(auto_goal_radius(3, 1000, 10, 2), 8 * 5.526694571400 + 8, 1e-9);
  Scenario s = parse_scenario(kMinimal + "goal: {radius: 4}\n", "s.yaml");
  EXPECT_EQ(goal_radius(s, 35), 4.0);
  s.goal.radius.reset();
  EXPECT_EQ(goal_radius(s, 35), auto_goal_radius(2, 35, 10, 1.5));
}

TEST(Scenario, GoalRegionFollowsTheHeuristicUnlessGiven) {
  Scenario s = parse_scenario(kMinimal, "s.yaml");
  EXPECT_FALSE(s.goal.region.has_value());
  EXPECT_EQ(goal_region(s), GoalRegion::Geodesic);
  s.heuristic = Heuristic::Euclidean;  // --heuristic euclidean over a region: auto scenario
  EXPECT_EQ(goal_region(s), GoalRegion::Ball);
  EXPECT_NO_THROW(check_mode(s));
  s.goal.region = GoalRegion::Geodesic;
  EXPECT_THROW(check_mode(s), InputError);
  EXPECT_EQ(parse_scenario(kMinimal + "goal: {region: ball}\n", "s.yaml").goal.region, GoalRegion::Ball);
  EXPECT_FALSE(parse_scenario(kMinimal + "goal: {region: auto}\n", "s.yaml").goal.region.has_value());
  expect_error(kMinimal + "goal: {region: box}\n", 4, 16, "goal.region: expected one of auto geodesic ball");
  expect_error(kMinimal + "heuristic: euclidean\ngoal: {region: geodesic}\n", 5, 16,
               "it needs heuristic: geodesic");
}

// ---- worlds ----

TEST(ScenarioWorld, BuiltinWorldAndChecks) {
  const Scenario s = parse_scenario(kMinimal, "s.yaml");
  const ScenarioWorld w = load_world(s);
  ASSERT_TRUE(std::holds_alternative<World2>(w.world));
  EXPECT_EQ(std::get<World2>(w.world).bounds().max, Vec2(180, 280));
  EXPECT_GE(w.generator_attempts, 1);
  EXPECT_NO_THROW(check_against_world(s, w));
}

TEST(ScenarioWorld, StartInsideAnObstacleIsReportedAtItsKey) {
  const std::string text =
      "dim: 2\n"
      "map: {file: ../../tests/data/movingai/den520d.map}\n"
      "radius: 10\n"
      "robots: {count: 3, radius: 1, start: [1.5, 1.5]}\n"
      "goal: {position: [59.5, 102.5]}\n";
  const Scenario s = parse_scenario(text, kPresets + "/x.yaml");
  const ScenarioWorld w = load_world(s);
  try {
    check_against_world(s, w);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.line, 4);
    EXPECT_EQ(e.col, 38);
    EXPECT_NE(e.message.find("robots.start: (1.5, 1.5) is not in the free space"),
              std::string::npos)
        << e.what();
  }
  // Keys without a written value fall back to their written parent.
  const InputError e = scenario_error(s, "robots.seed", "x");
  EXPECT_EQ(e.line, 4);
  EXPECT_EQ(e.col, 9);
  EXPECT_EQ(scenario_error(s, "planner.eta", "x").line, 0);
}

TEST(ScenarioWorld, MapFileErrorsNameTheMapFile) {
  const Scenario s = parse_scenario(
      "dim: 2\nmap: {file: missing.map}\nradius: 10\nrobots: {count: 1, radius: 1, start: [0, 0]}\n"
      "goal: {position: [1, 1]}\n",
      "/nonexistent/s.yaml");
  try {
    load_world(s);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file, "/nonexistent/missing.map");
  }
}

TEST(ScenarioWorld, PositionsFile) {
  const fs::path dir = fs::temp_directory_path() / "ripsnav_scenario_test";
  fs::create_directories(dir);
  {
    std::ofstream(dir / "team.csv") << "x,y\n1,2\n3,4\n";
    std::ofstream(dir / "team3.csv") << "x,y,z\n1,2,3\n";
  }
  const std::string text = "dim: 2\nmap: {builtin: thesis-free}\nrobots: {positions: team.csv}\n";
  const Scenario s = parse_scenario(text, (dir / "s.yaml").string());
  EXPECT_EQ(load_robot_positions(s), (std::vector<std::vector<double>>{{1, 2}, {3, 4}}));
  EXPECT_NO_THROW(check_against_world(s, load_world(s)));
  const Scenario t =
      parse_scenario("dim: 2\nmap: {builtin: thesis-free}\nrobots: {positions: team3.csv}\n",
                     (dir / "s.yaml").string());
  EXPECT_THROW(load_robot_positions(t), InputError);
  fs::remove_all(dir);
}

// Every preset parses, builds its world and passes the position checks.
TEST(ScenarioPresets, AllLoad) {
  int count = 0;
  for (const auto& entry : fs::directory_iterator(kPresets)) {
    if (entry.path().extension() != ".yaml") continue;
    ++count;
    const std::string path = entry.path().string();
    SCOPED_TRACE(path);
    const Scenario s = load_scenario(path);
    const ScenarioWorld w = load_world(s);
    EXPECT_NO_THROW(check_against_world(s, w));
    EXPECT_EQ(parse_scenario(resolved_yaml(s), path), s);
    if (s.map.source != MapSource::Builtin) {
      EXPECT_TRUE(fs::exists(s.map.file));
    }
  }
  EXPECT_GE(count, 7);
}

TEST(ScenarioPresets, RealMapPresets) {
  const Scenario den = load_scenario(kPresets + "/den520d.yaml");
  EXPECT_EQ(den.map.source, MapSource::MovingAi);
  const auto w = load_world(den);
  EXPECT_EQ(std::get<World2>(w.world).bounds().max, Vec2(256, 257));
  const Scenario tb = load_scenario(kPresets + "/turtlebot3_world.yaml");
  EXPECT_EQ(tb.map.source, MapSource::Ros);
  EXPECT_EQ(tb.robots.radius, 0.105);
  EXPECT_EQ(tb.radius, 1.0);
  const Scenario cube = load_scenario(kPresets + "/cube_mesh.yaml");
  const auto wc = load_world(cube);
  const World3& w3 = std::get<World3>(wc.world);
  EXPECT_TRUE(w3.all_closed());
  EXPECT_EQ(w3.bounds().min, Vec3(-5, -5, -5));
  EXPECT_TRUE(w3.in_obstacle(Vec3(0, 0, 0)));
}

TEST(ScenarioWorld, RosScaleMultipliesCoordinates) {
  const std::string text =
      "dim: 2\nmap: {file: ../../tests/data/ros/turtlebot3_world.yaml, scale: 2}\nradius: 2\n"
      "robots: {count: 1, radius: 0.2, start: [-4, 0]}\ngoal: {position: [3.6, 0]}\n";
  const Scenario s = parse_scenario(text, kPresets + "/x.yaml");
  const auto w = load_world(s);
  const World2& w2 = std::get<World2>(w.world);
  EXPECT_EQ(w2.bounds().min, Vec2(-20, -20));
  EXPECT_NO_THROW(check_against_world(s, w));
}

}  // namespace
}  // namespace ripsnav

namespace ripsnav {
namespace {

// Issue 18: the grid maps' widths are scenario keys; start and goal come from the map.
TEST(ScenarioGridMaps, KeysDefaultsFrameAndRoundTrip) {
  const Scenario r = parse_scenario(
      "dim: 2\nmap: {builtin: rooms, seed: 4, door: 5, room: 30}\nrobots: {count: 35}\n", "s.yaml");
  EXPECT_EQ(r.map.door, 5);
  EXPECT_EQ(r.map.room, 30);
  EXPECT_EQ(r.map.corridor, 3);  // default, unused by rooms
  // round(160 / 30) = 5 rooms of pitch 30: bounds [0, 149]; start and goal: corner room centres.
  EXPECT_EQ(r.robots.start, (std::vector<double>{14.5, 14.5}));
  EXPECT_EQ(r.goal.position, (std::vector<double>{134.5, 134.5}));
  EXPECT_NE(resolved_yaml(r).find("  door: 5\n  room: 30\n"), std::string::npos);
  EXPECT_EQ(parse_scenario(resolved_yaml(r), "s.yaml"), r);
  const GeneratorDef d = generator_def(r.map);
  EXPECT_EQ(d.name, "rooms");
  EXPECT_EQ(d.seed, 4u);
  EXPECT_EQ(d.door, 5);
  EXPECT_EQ(d.room, 30);

  const Scenario m = parse_scenario(
      "dim: 2\nmap: {builtin: maze, corridor: 4, hall: 12}\nrobots: {count: 10}\n", "s.yaml");
  EXPECT_EQ(m.map.corridor, 4);
  EXPECT_EQ(m.map.hall, 12);
  // Pitch 5, halls of ceil(12 / 5) = 3 cells (14 free), 32 cells per side: bounds [0, 159].
  EXPECT_EQ(m.robots.start, (std::vector<double>{7, 7}));
  EXPECT_EQ(m.goal.position, (std::vector<double>{152, 152}));
  EXPECT_NE(resolved_yaml(m).find("  corridor: 4\n  hall: 12\n"), std::string::npos);
  EXPECT_EQ(parse_scenario(resolved_yaml(m), "s.yaml"), m);
  const ScenarioWorld w = load_world(m);
  EXPECT_NO_THROW(check_against_world(m, w));
  EXPECT_EQ(std::get<World2>(w.world).bounds().max, Vec2(159, 159));
  // Other built-ins write no grid keys.
  EXPECT_EQ(resolved_yaml(parse_scenario(kMinimal, "s.yaml")).find("door:"), std::string::npos);
}

TEST(ScenarioGridMaps, ErrorsNameTheKey) {
  expect_error("dim: 2\nmap: {builtin: rooms, door: 2}\nrobots: {count: 3}\n", 2, 29,
               "map.door: expected an integer in [3, 39], got '2'");
  expect_error("dim: 2\nmap: {builtin: rooms, room: 20, door: 20}\nrobots: {count: 3}\n", 2, 39,
               "map.door: expected an integer in [3, 19], got '20'");
  expect_error("dim: 2\nmap: {builtin: rooms, room: 3}\nrobots: {count: 3}\n", 2, 29,
               "map.room: expected an integer in [4, 200]");
  expect_error("dim: 2\nmap: {builtin: rooms, door: 3.5}\nrobots: {count: 3}\n", 2, 29,
               "map.door: expected an integer in [3, 39], got '3.5'");
  expect_error("dim: 2\nmap: {builtin: rooms, corridor: 3}\nrobots: {count: 3}\n", 2, 23,
               "map.corridor: not an option of a rooms map (allowed: builtin seed scale door "
               "room)");
  expect_error("dim: 2\nmap: {builtin: maze, door: 3}\nrobots: {count: 3}\n", 2, 22,
               "map.door: not an option of a maze map (allowed: builtin seed scale corridor hall)");
  expect_error("dim: 2\nmap: {builtin: maze, corridor: 101}\nrobots: {count: 3}\n", 2, 32,
               "map.corridor: expected an integer in [3, 100]");
  expect_error("dim: 2\nmap: {builtin: maze, hall: 0}\nrobots: {count: 3}\n", 2, 28,
               "map.hall: expected an integer in [1, 200]");
  expect_error("dim: 2\nmap: {builtin: maze, scale: 5}\nrobots: {count: 3}\n", 2, 29,
               "map.scale: expected a number in [0.5, 4]");
  expect_error("dim: 2\nmap: {builtin: thesis-dense, door: 3}\nrobots: {count: 3}\n", 2, 30,
               "map.door: not an option of a built-in map (allowed: builtin seed scale)");
  expect_error("dim: 2\nmap: {file: x.map, hall: 3}\nrobots: {count: 3, radius: 1}\n", 2, 20,
               "map.hall: not an option of a movingai map");
}

}  // namespace
}  // namespace ripsnav
