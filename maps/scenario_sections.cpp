#include <algorithm>
#include <set>

#include "maps/generators_grid.hpp"
#include "maps/input_error.hpp"
#include "maps/points_csv.hpp"
#include "maps/scenario_parse.hpp"

namespace ripsnav::scenario_detail {
namespace {

// Upper bound of robots.density: half the densest packing of radius-r bodies.
double max_density(int dim, double R, double r) {
  const double q = R / r;
  if (dim == 2) return 0.5 * 0.9068996821171089 * q * q;  // pi / (2 sqrt 3)
  return 0.5 * 0.7404804896930610 * q * q * q;            // pi / (3 sqrt 2)
}

MapSource source_from_extension(const std::string& file) {
  return map_source_of_file(file).value_or(MapSource::Builtin);  // Builtin: "unknown"
}

// Every key of `f` must be one of `allowed` (the options of map kind `kind`).
void only_options(const Parser& p, const Fields& f, std::initializer_list<std::string_view> allowed,
                  const std::string& kind) {
  for (const auto& e : f.entries)
    if (std::find(allowed.begin(), allowed.end(), e.first) == allowed.end()) {
      std::string msg = "map." + e.first + ": not an option of " + kind + " (allowed:";
      for (const auto a : allowed) (msg += ' ') += a;
      p.fail(e.second.first, msg + ")");
    }
}

// door/room (rooms) and corridor/hall (maze), after the keys were checked.
void parse_grid_options(const Parser& p, const Fields& f, MapSpec& m) {
  if (const auto* e = f.find("room"))
    m.room = p.integer(e->second, "map.room", kMinDoor + 1, kMaxRoom);
  // A door lies within one wall: at most room - 1 wide.
  if (const auto* e = f.find("door"))
    m.door = p.integer(e->second, "map.door", kMinDoor, m.room - 1);
  if (const auto* e = f.find("corridor"))
    m.corridor = p.integer(e->second, "map.corridor", kMinDoor, kMaxCorridor);
  if (const auto* e = f.find("hall")) m.hall = p.integer(e->second, "map.hall", 1, kMaxHall);
}

void parse_builtin_map(const Parser& p, const Fields& f, int dim, MapSpec& m) {
  const YAML::Node& b = f.find("builtin")->second;
  m.source = MapSource::Builtin;
  m.builtin = p.text(b, "map.builtin");
  if (m.builtin == "rooms") {
    only_options(p, f, {"builtin", "seed", "scale", "door", "room"}, "a rooms map");
  } else if (m.builtin == "maze") {
    only_options(p, f, {"builtin", "seed", "scale", "corridor", "hall"}, "a maze map");
  } else {
    only_options(p, f, {"builtin", "seed", "scale"}, "a built-in map");
  }
  const auto info = find_builtin(m.builtin);
  if (!info || info->dim != dim) {
    std::string msg = "map.builtin: expected a " + std::to_string(dim) + "D built-in map (";
    bool first = true;
    for (const auto& i : builtin_maps())
      if (i.dim == dim) {
        (msg += first ? "" : ", ") += i.name;
        first = false;
      }
    msg += "), got " + maptext::quote(m.builtin);
    if (info) msg += ", a " + std::to_string(info->dim) + "D map";
    p.fail(b, msg);
  }
  if (const auto* e = f.find("seed")) m.seed = p.seed(e->second, "map.seed");
  if (const auto* e = f.find("scale")) {
    const double hi = info->max_scale;
    m.scale = p.number(
        e->second, "map.scale", [&](double v) { return v >= kMinGeneratorScale && v <= hi; },
        "in [" + fmt(kMinGeneratorScale) + ", " + fmt(hi) + "]");
  }
  parse_grid_options(p, f, m);
}

void parse_unknown(const Parser& p, const Fields& f, MapSpec& m) {
  if (const auto* e = f.find("unknown"))
    m.unknown = p.choice<UnknownCells>(
        e->second, "map.unknown",
        {{"occupied", UnknownCells::Occupied}, {"free", UnknownCells::Free}});
}

void parse_bounds(const Parser& p, const Fields& f, MapSpec& m) {
  if (const auto* e = f.find("bounds")) {
    const Fields b = p.fields(e->second, "map.bounds", {"min", "max"});
    m.bounds_min = p.point(p.require(b, "min"), "map.bounds.min", 3);
    m.bounds_max = p.point(p.require(b, "max"), "map.bounds.max", 3);
    for (int k = 0; k < 3; ++k)
      if (!(m.bounds_min[k] < m.bounds_max[k]))
        p.fail(b.find("max")->second, "map.bounds: expected min < max on every axis, got " +
                                          fmt(m.bounds_min[k]) + " >= " + fmt(m.bounds_max[k]) +
                                          " on axis " + "xyz"[k]);
  }
}

// The format-specific options of a file map, once its source is known.
void parse_file_options(const Parser& p, const Fields& f, MapSpec& m) {
  switch (m.source) {
    case MapSource::MovingAi:
      only_options(p, f, {"file", "format", "resolution", "origin"}, "a movingai map");
      if (const auto* e = f.find("resolution"))
        m.resolution = p.positive(e->second, "map.resolution");
      if (const auto* e = f.find("origin")) m.origin = p.point(e->second, "map.origin", 2);
      break;
    case MapSource::Ros:
      only_options(p, f, {"file", "format", "scale", "unknown"}, "a ros map");
      if (const auto* e = f.find("scale")) m.scale = p.positive(e->second, "map.scale");
      parse_unknown(p, f, m);
      break;
    case MapSource::Mesh:
      only_options(p, f, {"file", "format", "bounds"}, "a mesh map");
      parse_bounds(p, f, m);
      break;
    case MapSource::OctoMap:
      only_options(p, f, {"file", "format", "bounds", "unknown"}, "an octomap map");
      parse_bounds(p, f, m);
      parse_unknown(p, f, m);
      break;
    case MapSource::WorldJson:
      only_options(p, f, {"file", "format"}, "a world map");
      break;
    case MapSource::Builtin:
      break;
  }
}

void parse_file_map(const Parser& p, const Fields& f, int dim, const YAML::Node& dim_node,
                    MapSpec& m) {
  const YAML::Node& file = f.find("file")->second;
  m.file = p.path(file, "map.file");
  if (const auto* e = f.find("format")) {
    m.source = p.choice<MapSource>(e->second, "map.format",
                                   {{"movingai", MapSource::MovingAi},
                                    {"ros", MapSource::Ros},
                                    {"mesh", MapSource::Mesh},
                                    {"world", MapSource::WorldJson},
                                    {"octomap", MapSource::OctoMap}});
  } else {
    m.source = source_from_extension(m.file);
    if (m.source == MapSource::Builtin)
      p.fail(file,
             "map.file: cannot tell the format of " + maptext::quote(file.Scalar()) +
                 " from its extension (.map, .yaml, .off, .obj, .stl, .json, .bt); set map.format");
  }
  const int file_dim = m.source == MapSource::Mesh || m.source == MapSource::OctoMap ? 3
                       : m.source == MapSource::WorldJson                            ? 0
                                                                                     : 2;
  if (file_dim != 0 && file_dim != dim)
    p.fail(dim_node, "dim: expected " + std::to_string(file_dim) +
                         (m.source == MapSource::OctoMap ? " for an " : " for a ") +
                         to_string(m.source) + " map, got " + std::to_string(dim));
  parse_file_options(p, f, m);
}

// One event's body: its key path ("events[2].fail") and the checks all kinds share.
struct EventBody {
  const Parser& p;
  const YAML::Node& body;
  std::string path;
  std::int64_t max_steps;
  std::int64_t step(const Fields& b) const {
    return p.integer(p.require(b, "step"), path + ".step", 0, max_steps);
  }
  void one_of(const Fields& b, const char* a, const char* c) const {
    if (b.has(a) == b.has(c))
      p.fail(body, path + ": expected exactly one of '" + a + "' or '" + c + "', got " +
                       (b.has(a) ? "both" : "neither"));
  }
};

FailEvent parse_fail_event(const EventBody& ev) {
  const Parser& p = ev.p;
  const std::string& path = ev.path;
  const Fields b = p.fields(ev.body, path, {"step", "robots", "count"});
  FailEvent e;
  e.step = ev.step(b);
  ev.one_of(b, "robots", "count");
  if (const auto* c = b.find("count")) {
    e.count = p.integer(c->second, path + ".count", 1, kMaxScenarioRobots);
  } else {
    const YAML::Node& ids = b.find("robots")->second;
    if (!ids.IsSequence() || ids.size() == 0)
      p.fail(ids, path + ".robots: expected a non-empty list of robot ids, got " + node_kind(ids));
    std::set<std::int64_t> seen;
    for (std::size_t k = 0; k < ids.size(); ++k) {
      const std::int64_t id =
          p.integer(ids[k], path + ".robots[" + std::to_string(k) + "]", 0, 2 * kMaxScenarioRobots);
      if (!seen.insert(id).second)
        p.fail(ids[k], path + ".robots: robot " + std::to_string(id) + " is listed twice");
      e.robots.push_back(id);
    }
  }
  return e;
}

InsertEvent parse_insert_event(const EventBody& ev, int dim) {
  const Parser& p = ev.p;
  const std::string& path = ev.path;
  const Fields b = p.fields(ev.body, path, {"step", "positions", "count"});
  InsertEvent e;
  e.step = ev.step(b);
  ev.one_of(b, "positions", "count");
  if (const auto* c = b.find("count")) {
    e.count = p.integer(c->second, path + ".count", 1, kMaxScenarioRobots);
  } else {
    const YAML::Node& pts = b.find("positions")->second;
    if (!pts.IsSequence() || pts.size() == 0)
      p.fail(pts, path + ".positions: expected a non-empty list of points, got " + node_kind(pts));
    for (std::size_t k = 0; k < pts.size(); ++k)
      e.positions.push_back(p.point(pts[k], path + ".positions[" + std::to_string(k) + "]", dim));
  }
  return e;
}

GoalEvent parse_goal_event(const EventBody& ev, int dim) {
  const Fields b = ev.p.fields(ev.body, ev.path, {"step", "position"});
  GoalEvent e;
  e.step = ev.step(b);
  e.position = ev.p.point(ev.p.require(b, "position"), ev.path + ".position", dim);
  return e;
}

}  // namespace

void parse_map(const Parser& p, const YAML::Node& n, int dim, const YAML::Node& dim_node,
               MapSpec& m) {
  const Fields f = p.fields(
      n, "map",
      {"builtin", "file", "format", "seed", "scale", "resolution", "origin", "bounds", "unknown",
       "door", "room", "corridor", "hall"});
  if (f.has("builtin") == f.has("file"))
    p.fail(n, std::string("map: expected exactly one of 'builtin' or 'file', got ") +
                  (f.has("file") ? "both" : "neither"));
  if (f.has("builtin")) {
    parse_builtin_map(p, f, dim, m);
    return;
  }
  parse_file_map(p, f, dim, dim_node, m);
}

void parse_robots(const Parser& p, const YAML::Node& n, Scenario& s,
                  const std::optional<BuiltinFrame>& frame) {
  RobotsSpec& r = s.robots;
  const Fields f = p.fields(
      n, "robots", {"count", "positions", "radius", "start", "seed", "density", "max_speed"});
  if (f.has("count") == f.has("positions"))
    p.fail(n, std::string("robots: expected exactly one of 'count' or 'positions', got ") +
                  (f.has("count") ? "both" : "neither"));
  if (const auto* e = f.find("radius")) {
    r.radius = p.positive(e->second, "robots.radius");
  } else if (frame) {
    r.radius = frame->r;
  } else {
    p.require(f, "radius", " (file maps have no default robot radius)");
  }
  if (const auto* e = f.find("max_speed")) r.max_speed = p.positive(e->second, "robots.max_speed");
  if (const auto* e = f.find("positions")) {
    for (const auto key : {"start", "seed", "density"})
      if (const auto* x = f.find(key))
        p.fail(x->first, "robots." + std::string(key) + ": applies only with robots.count");
    r.positions = p.path(e->second, "robots.positions");
    return;
  }
  r.count = p.integer(f.find("count")->second, "robots.count", 1, kMaxScenarioRobots);
  if (const auto* e = f.find("start")) {
    r.start = p.point(e->second, "robots.start", s.dim);
  } else if (frame) {
    r.start = frame->start;
  } else {
    p.require(f, "start", " (file maps have no default start)");
  }
  if (const auto* e = f.find("seed")) r.seed = p.seed(e->second, "robots.seed");
  const double hi = max_density(s.dim, s.radius, r.radius);
  if (const auto* e = f.find("density")) {
    r.density = p.number(
        e->second, "robots.density", [&](double v) { return v > 0.0 && v <= hi; },
        "in (0, " + fmt(hi) + "] (half the densest packing of radius-" + fmt(r.radius) +
            " robots within R = " + fmt(s.radius) + ")");
  } else if (r.density > hi) {
    p.fail(n, "robots.density: the default " + fmt(r.density) + " exceeds " + fmt(hi) +
                  " (half the densest packing for this R and robot radius); set robots.density");
  }
}

void parse_delta(const Parser& p, const Fields& top, Scenario& s) {
  const double r = s.robots.radius;
  const std::string range = "in [r, R/2) = [" + fmt(r) + ", " + fmt(s.radius / 2) + ")";
  if (const auto* e = top.find("delta")) {
    s.delta = p.number(
        e->second, "delta", [&](double v) { return v >= r && v < s.radius / 2; }, range);
    return;
  }
  s.delta = std::max(r, 0.15 * s.radius);
  if (!(s.delta < s.radius / 2)) {
    const auto* at = top.find("robots");
    p.fail(at ? at->second : top.self, "delta: the default max(r, 0.15 R) = " + fmt(s.delta) +
                                           " is not " + range +
                                           "; the robot radius must be below R/2");
  }
}

void parse_goal(const Parser& p, const Fields& top, Scenario& s,
                const std::optional<BuiltinFrame>& frame) {
  const auto* g = top.find("goal");
  if (g == nullptr) {
    if (!frame) p.require(top, "goal", " (file maps have no default goal)");
    s.goal.position = frame->goal;
    return;
  }
  const Fields f = p.fields(g->second, "goal", {"position", "radius", "region"});
  if (const auto* e = f.find("position")) {
    s.goal.position = p.point(e->second, "goal.position", s.dim);
  } else if (frame) {
    s.goal.position = frame->goal;
  } else {
    p.require(f, "position", " (file maps have no default goal)");
  }
  if (const auto* e = f.find("radius")) {
    const YAML::Node& v = e->second;
    if (v.IsScalar() && v.Scalar() == "auto") {
      s.goal.radius.reset();
    } else {
      if (!(v.IsScalar() && v.Tag() != "!" && parse_number(v.Scalar()).ok()))
        p.fail(v, "goal.radius: expected a number > 0 or auto, got " + node_kind(v));
      s.goal.radius = p.positive(v, "goal.radius");
    }
  }
  if (const auto* e = f.find("region")) {
    const auto r = p.choice<int>(e->second, "goal.region", {{"auto", 0}, {"geodesic", 1}, {"ball", 2}});
    if (r == 1) s.goal.region = GoalRegion::Geodesic;
    if (r == 2) s.goal.region = GoalRegion::Ball;
  }
}

void parse_planner(const Parser& p, const YAML::Node& n, PlannerSpec& pl) {
  const Fields f =
      p.fields(n, "planner", {"tail", "eta", "max_candidates", "retry_candidates", "passage", "passage_relay", "pushes", "motion", "later_cap"});
  if (const auto* e = f.find("tail"))
    pl.tail = p.choice<TailRule>(e->second, "planner.tail",
                                 {{"deepest", TailRule::Deepest}, {"naive", TailRule::Naive}});
  if (const auto* e = f.find("eta"))
    pl.eta = p.number(
        e->second, "planner.eta", [](double v) { return v > 0.0 && v < 1.0; }, "in (0, 1)");
  if (const auto* e = f.find("max_candidates"))
    pl.max_candidates = p.integer(e->second, "planner.max_candidates", 1, 100000);
  if (const auto* e = f.find("retry_candidates"))
    pl.retry_candidates = p.integer(e->second, "planner.retry_candidates", 0, 100000);
  if (const auto* e = f.find("passage"))
    pl.passage = p.choice<bool>(e->second, "planner.passage", {{"true", true}, {"false", false}});
  if (const auto* e = f.find("passage_relay"))
    pl.passage_relay = p.choice<bool>(e->second, "planner.passage_relay", {{"true", true}, {"false", false}});
  if (const auto* e = f.find("pushes")) {
    const YAML::Node& v = e->second;
    if (!(v.IsScalar() && v.Tag() != "!" && v.Scalar() == "auto")) {
      const auto k = v.IsScalar() && v.Tag() != "!" ? maptext::parse_int(v.Scalar()) : std::nullopt;
      if (!k || *k < 1 || *k > 100000)
        p.fail(v, "planner.pushes: expected auto or an integer in [1, 100000], got " + node_kind(v));
      pl.pushes = *k;
    } else {
      pl.pushes = 0;
    }
  }
  if (const auto* e = f.find("motion"))
    pl.motion = p.choice<MotionMode>(
        e->second, "planner.motion",
        {{"concurrent", MotionMode::Concurrent}, {"sequential", MotionMode::Sequential}});
  if (const auto* e = f.find("later_cap"))
    pl.later_cap_per_component =
        p.choice<bool>(e->second, "planner.later_cap", {{"push", false}, {"component", true}});
}

void parse_events(const Parser& p, const YAML::Node& n, Scenario& s) {
  if (n.IsNull()) return;
  if (!n.IsSequence()) p.fail(n, "events: expected a list, got " + node_kind(n));
  for (std::size_t i = 0; i < n.size(); ++i) {
    const std::string name = "events[" + std::to_string(i) + "]";
    const YAML::Node ev = n[i];
    p.mark(name, ev);
    const Fields f = p.fields(ev, name, {"fail", "insert", "goal"});
    if (f.entries.size() != 1)
      p.fail(ev, name + ": expected exactly one of fail, insert, goal, got " +
                     std::to_string(f.entries.size()) + " keys");
    const std::string kind = f.entries[0].first;
    const EventBody body{p, f.entries[0].second.second, name + "." + kind, s.max_steps};
    if (kind == "fail") {
      s.events.emplace_back(parse_fail_event(body));
    } else if (kind == "insert") {
      s.events.emplace_back(parse_insert_event(body, s.dim));
    } else {
      s.events.emplace_back(parse_goal_event(body, s.dim));
    }
  }
}

}  // namespace ripsnav::scenario_detail
