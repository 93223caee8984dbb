#include "maps/scenario.hpp"

#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <numbers>
#include <set>
#include <sstream>
#include <utility>

#include "maps/generators.hpp"
#include "maps/input_error.hpp"
#include "maps/map_text.hpp"
#include "maps/mesh.hpp"
#include "maps/movingai.hpp"
#include "maps/octomap.hpp"
#include "maps/points_csv.hpp"
#include "maps/ros_map.hpp"
#include "maps/world_json.hpp"

namespace ripsnav {

const char* to_string(MapSource v) {
  switch (v) {
    case MapSource::Builtin:
      return "builtin";
    case MapSource::MovingAi:
      return "movingai";
    case MapSource::Ros:
      return "ros";
    case MapSource::Mesh:
      return "mesh";
    case MapSource::WorldJson:
      return "world";
    case MapSource::OctoMap:
      return "octomap";
  }
  return "?";
}
const char* to_string(UnknownCells v) { return v == UnknownCells::Free ? "free" : "occupied"; }
const char* to_string(Heuristic v) { return v == Heuristic::Euclidean ? "euclidean" : "geodesic"; }
const char* to_string(PlannerMode v) {
  return v == PlannerMode::Decentralized ? "decentralized" : "centralized";
}
const char* to_string(TailRule v) { return v == TailRule::Naive ? "naive" : "deepest"; }

namespace {

namespace fs = std::filesystem;

std::string fmt(double v) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

std::string node_kind(const YAML::Node& n) {
  switch (n.Type()) {
    case YAML::NodeType::Null:
      return "nothing";
    case YAML::NodeType::Sequence:
      return "a list";
    case YAML::NodeType::Map:
      return "a mapping";
    case YAML::NodeType::Scalar:
      return (n.Tag() == "!" ? "the quoted string " : "") + maptext::quote(n.Scalar());
    default:
      return "nothing";
  }
}

// A mapping's entries, checked: scalar keys, each known and present once.
struct Fields {
  YAML::Node self;
  std::string path;  // dotted prefix for messages ("" at the top, "robots." below)
  std::vector<std::pair<std::string, std::pair<YAML::Node, YAML::Node>>> entries;  // key, (k, v)
  const std::pair<YAML::Node, YAML::Node>* find(std::string_view key) const {
    for (const auto& e : entries)
      if (e.first == key) return &e.second;
    return nullptr;
  }
  bool has(std::string_view key) const { return find(key) != nullptr; }
};

class Parser {
 public:
  Parser(std::string file, fs::path base, KeyMarks* marks)
      : file_(std::move(file)), base_(std::move(base)), marks_(marks) {}

  [[noreturn]] void fail(const YAML::Node& at, const std::string& msg) const {
    const YAML::Mark m = at.Mark();
    if (m.line < 0) throw InputError(file_, msg);
    throw InputError(file_, m.line + 1, m.column + 1, msg);
  }

  Fields fields(const YAML::Node& n, const std::string& path,
                std::initializer_list<std::string_view> allowed) const {
    const std::string name = path.empty() ? "scenario" : path;
    if (!n.IsMap()) fail(n, name + ": expected a mapping, got " + node_kind(n));
    Fields f{n, path.empty() ? "" : path + ".", {}};
    for (auto it = n.begin(); it != n.end(); ++it) {
      const YAML::Node key = it->first;
      if (!key.IsScalar()) fail(key, name + ": expected a key name, got " + node_kind(key));
      const std::string k = key.Scalar();
      if (std::find(allowed.begin(), allowed.end(), k) == allowed.end()) {
        std::string msg = "unknown key " + maptext::quote(f.path + k) + "; expected one of:";
        for (const auto a : allowed) (msg += ' ') += a;
        fail(key, msg);
      }
      if (f.has(k)) fail(key, "duplicate key " + maptext::quote(f.path + k));
      if (it->second.IsNull() && !(path.empty() && k == "events"))
        fail(key, f.path + k + ": expected a value, got nothing");
      f.entries.push_back({k, {key, it->second}});
      mark(f.path + k, it->second.IsNull() ? key : it->second);  // empty events: at the key
    }
    return f;
  }

  const YAML::Node& require(const Fields& f, std::string_view key,
                            const std::string& why = "") const {
    const auto* e = f.find(key);
    if (e == nullptr) {
      const std::string where = f.path.empty() ? "scenario" : f.path.substr(0, f.path.size() - 1);
      fail(f.self, where + ": missing required key " + maptext::quote(key) + why);
    }
    return e->second;
  }

  double number(const YAML::Node& n, const std::string& name) const {
    if (n.IsScalar() && n.Tag() != "!") {
      const ParsedNumber p = parse_number(n.Scalar());
      if (p.ok()) return p.value;
    }
    fail(n, name + ": expected a finite number, got " + node_kind(n));
  }

  // Number with a range check; `range` describes it for the message.
  template <class Ok>
  double number(const YAML::Node& n, const std::string& name, Ok ok,
                const std::string& range) const {
    const double v = number(n, name);
    if (!ok(v))
      fail(n, name + ": expected a number " + range + ", got " + maptext::quote(n.Scalar()));
    return v;
  }
  double positive(const YAML::Node& n, const std::string& name) const {
    return number(
        n, name, [](double v) { return v > 0.0; }, "> 0");
  }

  std::int64_t integer(const YAML::Node& n, const std::string& name, std::int64_t lo,
                       std::int64_t hi) const {
    std::optional<std::int64_t> v;
    if (n.IsScalar() && n.Tag() != "!") v = maptext::parse_int(n.Scalar());
    if (!v || *v < lo || *v > hi)
      fail(n, name + ": expected an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) +
                  "], got " + node_kind(n));
    return *v;
  }

  std::uint64_t seed(const YAML::Node& n, const std::string& name) const {
    if (n.IsScalar() && n.Tag() != "!") {
      std::string_view s = n.Scalar();
      std::uint64_t v = 0;
      const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
      if (!s.empty() && ec == std::errc{} && end == s.data() + s.size()) return v;
    }
    fail(n, name + ": expected an integer in [0, 18446744073709551615], got " + node_kind(n));
  }

  std::string text(const YAML::Node& n, const std::string& name) const {
    if (!n.IsScalar() || n.Scalar().empty())
      fail(n, name + ": expected a non-empty string, got " + node_kind(n));
    return n.Scalar();
  }

  template <class E>
  E choice(const YAML::Node& n, const std::string& name,
           std::initializer_list<std::pair<std::string_view, E>> options) const {
    if (n.IsScalar())
      for (const auto& [word, value] : options)
        if (n.Scalar() == word) return value;
    std::string msg = name + ": expected one of";
    for (const auto& o : options) (msg += ' ') += o.first;
    fail(n, msg + ", got " + node_kind(n));
  }

  std::vector<double> point(const YAML::Node& n, const std::string& name, int dim) const {
    if (!n.IsSequence() || static_cast<int>(n.size()) != dim)
      fail(n, name + ": expected a list of " + std::to_string(dim) + " numbers, got " +
                  node_kind(n) + (n.IsSequence() ? " of " + std::to_string(n.size()) : ""));
    std::vector<double> p;
    for (std::size_t i = 0; i < n.size(); ++i) {
      p.push_back(number(n[i], name + "[" + std::to_string(i) + "]"));
      if (std::abs(p.back()) > kMaxAbsWorldCoordinate)
        fail(n[i], name + ": coordinate beyond the limit of 1e12");
    }
    return p;
  }

  std::string path(const YAML::Node& n, const std::string& name) const {
    const std::string p = text(n, name);
    return (base_ / fs::path(p)).lexically_normal().string();
  }

  void mark(const std::string& key, const YAML::Node& n) const {
    const YAML::Mark k = n.Mark();
    if (marks_ != nullptr && k.line >= 0) marks_->at.push_back({key, {k.line + 1, k.column + 1}});
  }

  const std::string& file() const { return file_; }

 private:
  std::string file_;
  fs::path base_;
  KeyMarks* marks_ = nullptr;
};

// Upper bound of robots.density: half the densest packing of radius-r bodies.
double max_density(int dim, double R, double r) {
  const double q = R / r;
  if (dim == 2) return 0.5 * 0.9068996821171089 * q * q;  // pi / (2 sqrt 3)
  return 0.5 * 0.7404804896930610 * q * q * q;            // pi / (3 sqrt 2)
}

MapSource source_from_extension(const std::string& file) {
  return map_source_of_file(file).value_or(MapSource::Builtin);  // Builtin: "unknown"
}

void parse_map(const Parser& p, const YAML::Node& n, int dim, const YAML::Node& dim_node,
               MapSpec& m) {
  const Fields f = p.fields(
      n, "map",
      {"builtin", "file", "format", "seed", "scale", "resolution", "origin", "bounds", "unknown"});
  if (f.has("builtin") == f.has("file"))
    p.fail(n, std::string("map: expected exactly one of 'builtin' or 'file', got ") +
                  (f.has("file") ? "both" : "neither"));
  auto only = [&](std::initializer_list<std::string_view> allowed, const std::string& kind) {
    for (const auto& e : f.entries)
      if (std::find(allowed.begin(), allowed.end(), e.first) == allowed.end()) {
        std::string msg = "map." + e.first + ": not an option of " + kind + " (allowed:";
        for (const auto a : allowed) (msg += ' ') += a;
        p.fail(e.second.first, msg + ")");
      }
  };
  if (f.has("builtin")) {
    only({"builtin", "seed", "scale"}, "a built-in map");
    const YAML::Node& b = f.find("builtin")->second;
    m.source = MapSource::Builtin;
    m.builtin = p.text(b, "map.builtin");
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
      const double hi = dim == 2 ? kMaxGeneratorScale2 : kMaxGeneratorScale3;
      m.scale = p.number(
          e->second, "map.scale", [&](double v) { return v >= kMinGeneratorScale && v <= hi; },
          "in [" + fmt(kMinGeneratorScale) + ", " + fmt(hi) + "]");
    }
    return;
  }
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
  auto unknown = [&] {
    if (const auto* e = f.find("unknown"))
      m.unknown = p.choice<UnknownCells>(
          e->second, "map.unknown",
          {{"occupied", UnknownCells::Occupied}, {"free", UnknownCells::Free}});
  };
  auto bounds = [&] {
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
  };
  if (file_dim != 0 && file_dim != dim)
    p.fail(dim_node, "dim: expected " + std::to_string(file_dim) +
                         (m.source == MapSource::OctoMap ? " for an " : " for a ") +
                         to_string(m.source) + " map, got " + std::to_string(dim));
  switch (m.source) {
    case MapSource::MovingAi:
      only({"file", "format", "resolution", "origin"}, "a movingai map");
      if (const auto* e = f.find("resolution"))
        m.resolution = p.positive(e->second, "map.resolution");
      if (const auto* e = f.find("origin")) m.origin = p.point(e->second, "map.origin", 2);
      break;
    case MapSource::Ros:
      only({"file", "format", "scale", "unknown"}, "a ros map");
      if (const auto* e = f.find("scale")) m.scale = p.positive(e->second, "map.scale");
      unknown();
      break;
    case MapSource::Mesh:
      only({"file", "format", "bounds"}, "a mesh map");
      bounds();
      break;
    case MapSource::OctoMap:
      only({"file", "format", "bounds", "unknown"}, "an octomap map");
      bounds();
      unknown();
      break;
    case MapSource::WorldJson:
      only({"file", "format"}, "a world map");
      break;
    case MapSource::Builtin:
      break;
  }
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
  const Fields f = p.fields(g->second, "goal", {"position", "radius"});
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
}

void parse_planner(const Parser& p, const YAML::Node& n, PlannerSpec& pl) {
  const Fields f = p.fields(n, "planner", {"tail", "eta", "max_candidates"});
  if (const auto* e = f.find("tail"))
    pl.tail = p.choice<TailRule>(e->second, "planner.tail",
                                 {{"deepest", TailRule::Deepest}, {"naive", TailRule::Naive}});
  if (const auto* e = f.find("eta"))
    pl.eta = p.number(
        e->second, "planner.eta", [](double v) { return v > 0.0 && v < 1.0; }, "in (0, 1)");
  if (const auto* e = f.find("max_candidates"))
    pl.max_candidates = p.integer(e->second, "planner.max_candidates", 1, 100000);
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
    const YAML::Node& body = f.entries[0].second.second;
    const std::string path = name + "." + kind;
    auto step = [&](const Fields& b) {
      return p.integer(p.require(b, "step"), path + ".step", 0, s.max_steps);
    };
    auto one_of = [&](const Fields& b, const char* a, const char* c) {
      if (b.has(a) == b.has(c))
        p.fail(body, path + ": expected exactly one of '" + a + "' or '" + c + "', got " +
                         (b.has(a) ? "both" : "neither"));
    };
    if (kind == "fail") {
      const Fields b = p.fields(body, path, {"step", "robots", "count"});
      FailEvent e;
      e.step = step(b);
      one_of(b, "robots", "count");
      if (const auto* c = b.find("count")) {
        e.count = p.integer(c->second, path + ".count", 1, kMaxScenarioRobots);
      } else {
        const YAML::Node& ids = b.find("robots")->second;
        if (!ids.IsSequence() || ids.size() == 0)
          p.fail(ids,
                 path + ".robots: expected a non-empty list of robot ids, got " + node_kind(ids));
        std::set<std::int64_t> seen;
        for (std::size_t k = 0; k < ids.size(); ++k) {
          const std::int64_t id = p.integer(ids[k], path + ".robots[" + std::to_string(k) + "]", 0,
                                            2 * kMaxScenarioRobots);
          if (!seen.insert(id).second)
            p.fail(ids[k], path + ".robots: robot " + std::to_string(id) + " is listed twice");
          e.robots.push_back(id);
        }
      }
      s.events.emplace_back(std::move(e));
    } else if (kind == "insert") {
      const Fields b = p.fields(body, path, {"step", "positions", "count"});
      InsertEvent e;
      e.step = step(b);
      one_of(b, "positions", "count");
      if (const auto* c = b.find("count")) {
        e.count = p.integer(c->second, path + ".count", 1, kMaxScenarioRobots);
      } else {
        const YAML::Node& pts = b.find("positions")->second;
        if (!pts.IsSequence() || pts.size() == 0)
          p.fail(pts,
                 path + ".positions: expected a non-empty list of points, got " + node_kind(pts));
        for (std::size_t k = 0; k < pts.size(); ++k)
          e.positions.push_back(
              p.point(pts[k], path + ".positions[" + std::to_string(k) + "]", s.dim));
      }
      s.events.emplace_back(std::move(e));
    } else {
      const Fields b = p.fields(body, path, {"step", "position"});
      GoalEvent e;
      e.step = step(b);
      e.position = p.point(p.require(b, "position"), path + ".position", s.dim);
      s.events.emplace_back(std::move(e));
    }
  }
}

// Records where each document starts; ignores everything else.
class DocumentStarts : public YAML::EventHandler {
 public:
  YAML::Mark start;
  void OnDocumentStart(const YAML::Mark& m) override { start = m; }
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark&, YAML::anchor_t) override {}
  void OnAlias(const YAML::Mark&, YAML::anchor_t) override {}
  void OnScalar(const YAML::Mark&, const std::string&, YAML::anchor_t,
                const std::string&) override {}
  void OnSequenceStart(const YAML::Mark&, const std::string&, YAML::anchor_t,
                       YAML::EmitterStyle::value) override {}
  void OnSequenceEnd() override {}
  void OnMapStart(const YAML::Mark&, const std::string&, YAML::anchor_t,
                  YAML::EmitterStyle::value) override {}
  void OnMapEnd() override {}
};

// Exactly one document. yaml-cpp 0.7 does not consume a ',' outside any collection (",a" or
// "{a: 1},"): every further document starts at that same token, so YAML::LoadAll never ends.
// The document loop here is bounded and reports such a token.
void check_single_document(std::string_view text, const std::string& name) {
  std::istringstream in{std::string(text)};
  YAML::Parser parser(in);
  std::vector<YAML::Mark> starts;
  for (int k = 0; k < 3; ++k) {
    DocumentStarts d;
    if (!parser.HandleNextDocument(d)) break;
    if (!starts.empty() && d.start.pos == starts.back().pos)
      throw InputError(name, d.start.line + 1, d.start.column + 1,
                       "invalid YAML: unexpected ',' outside a flow collection");
    starts.push_back(d.start);
  }
  if (starts.size() > 1)
    throw InputError(name, starts[1].line + 1, starts[1].column + 1,
                     "expected one YAML document, got more");
}

Scenario parse(std::string_view text, const std::string& name) {
  fs::path base = fs::path(name).parent_path();
  std::error_code ec;
  base = fs::absolute(base.empty() ? fs::path(".") : base, ec);
  Scenario s;
  s.file = name;
  Parser p(name, base, &s.marks);
  if (text.size() > kMaxScenarioBytes)
    throw InputError(name, "scenario is larger than the limit of " +
                               std::to_string(kMaxScenarioBytes) + " bytes");
  YAML::Node root;
  try {
    check_single_document(text, name);
    root = YAML::Load(std::string(text));
  } catch (const YAML::Exception& e) {
    if (e.mark.line < 0) throw InputError(name, "invalid YAML: " + e.msg);
    throw InputError(name, e.mark.line + 1, e.mark.column + 1, "invalid YAML: " + e.msg);
  }
  if (root.IsNull())
    throw InputError(name, 1, 1,
                     "expected a mapping of scenario keys (dim, map, robots, ...), got an empty "
                     "file");

  const Fields top = p.fields(root, "",
                              {"dim", "map", "radius", "delta", "robots", "goal", "heuristic",
                               "mode", "max_steps", "planner", "events"});
  const YAML::Node& dim_node = p.require(top, "dim");
  s.dim = static_cast<int>(p.integer(dim_node, "dim", 2, 3));
  parse_map(p, p.require(top, "map"), s.dim, dim_node, s.map);
  std::optional<BuiltinFrame> frame;
  if (s.map.source == MapSource::Builtin)
    frame = builtin_frame(*find_builtin(s.map.builtin), s.map.scale);
  if (const auto* e = top.find("radius")) {
    s.radius = p.number(
        e->second, "radius", [](double v) { return v > 0.0 && v <= 1e9; }, "in (0, 1e9]");
  } else if (frame) {
    s.radius = frame->R;
  } else {
    p.require(top, "radius", " (file maps have no default radius)");
  }
  parse_robots(p, p.require(top, "robots"), s, frame);
  parse_delta(p, top, s);
  parse_goal(p, top, s, frame);
  if (const auto* e = top.find("heuristic"))
    s.heuristic = p.choice<Heuristic>(
        e->second, "heuristic",
        {{"geodesic", Heuristic::Geodesic}, {"euclidean", Heuristic::Euclidean}});
  if (const auto* e = top.find("mode"))
    s.mode = p.choice<PlannerMode>(
        e->second, "mode",
        {{"centralized", PlannerMode::Centralized}, {"decentralized", PlannerMode::Decentralized}});
  if (const auto* e = top.find("max_steps"))
    s.max_steps = p.integer(e->second, "max_steps", 1, kMaxScenarioSteps);
  if (const auto* e = top.find("planner")) parse_planner(p, e->second, s.planner);
  if (const auto* e = top.find("events")) parse_events(p, e->second, s);
  return s;
}

// ---- emitting ----

std::string quoted(const std::string& s) {
  std::string out = "\"";
  for (const char c : s) {
    const auto u = static_cast<unsigned char>(c);
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (u < 0x20 || u == 0x7f) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02x", u);
      out += buf;
    } else {
      out += c;
    }
  }
  return out + "\"";
}

std::string list(const std::vector<double>& v) {
  std::string out = "[";
  for (std::size_t i = 0; i < v.size(); ++i) out += (i ? ", " : "") + fmt(v[i]);
  return out + "]";
}

std::string emit_map(const MapSpec& m) {
  std::ostringstream o;
  o << "map:\n";
  if (m.source == MapSource::Builtin) {
    o << "  builtin: " << m.builtin << "\n  seed: " << m.seed << "\n  scale: " << fmt(m.scale)
      << "\n";
    return o.str();
  }
  o << "  file: " << quoted(m.file) << "\n  format: " << to_string(m.source) << "\n";
  switch (m.source) {
    case MapSource::MovingAi:
      o << "  resolution: " << fmt(m.resolution) << "\n  origin: " << list(m.origin) << "\n";
      break;
    case MapSource::Ros:
      o << "  scale: " << fmt(m.scale) << "\n  unknown: " << to_string(m.unknown) << "\n";
      break;
    case MapSource::Mesh:
    case MapSource::OctoMap:
      if (!m.bounds_min.empty())
        o << "  bounds: {min: " << list(m.bounds_min) << ", max: " << list(m.bounds_max) << "}\n";
      if (m.source == MapSource::OctoMap) o << "  unknown: " << to_string(m.unknown) << "\n";
      break;
    default:
      break;
  }
  return o.str();
}

std::string emit_event(const ScenarioEvent& ev) {
  std::ostringstream o;
  if (const auto* f = std::get_if<FailEvent>(&ev)) {
    o << "  - fail: {step: " << f->step;
    if (f->count > 0) {
      o << ", count: " << f->count;
    } else {
      o << ", robots: [";
      for (std::size_t i = 0; i < f->robots.size(); ++i) o << (i ? ", " : "") << f->robots[i];
      o << "]";
    }
  } else if (const auto* in = std::get_if<InsertEvent>(&ev)) {
    o << "  - insert: {step: " << in->step;
    if (in->count > 0) {
      o << ", count: " << in->count;
    } else {
      o << ", positions: [";
      for (std::size_t i = 0; i < in->positions.size(); ++i)
        o << (i ? ", " : "") << list(in->positions[i]);
      o << "]";
    }
  } else {
    const auto& g = std::get<GoalEvent>(ev);
    o << "  - goal: {step: " << g.step << ", position: " << list(g.position);
  }
  o << "}\n";
  return o.str();
}

}  // namespace

std::optional<MapSource> map_source_of_file(std::string_view file) {
  using maptext::iequals_suffix;
  if (iequals_suffix(file, ".map")) return MapSource::MovingAi;
  if (iequals_suffix(file, ".yaml") || iequals_suffix(file, ".yml")) return MapSource::Ros;
  if (iequals_suffix(file, ".off") || iequals_suffix(file, ".obj") || iequals_suffix(file, ".stl"))
    return MapSource::Mesh;
  if (iequals_suffix(file, ".json")) return MapSource::WorldJson;
  if (iequals_suffix(file, ".bt")) return MapSource::OctoMap;
  return std::nullopt;
}

Scenario parse_scenario(std::string_view text, const std::string& name) {
  return parse(text, name);
}

Scenario load_scenario(const std::string& path) {
  return parse_scenario(maptext::read_file(path, kMaxScenarioBytes), path);
}

std::string resolved_yaml(const Scenario& s) {
  std::ostringstream o;
  o << "# " << s.file << " with every default filled in\n";
  o << "dim: " << s.dim << "\n" << emit_map(s.map);
  o << "radius: " << fmt(s.radius) << "\ndelta: " << fmt(s.delta) << "\n";
  const RobotsSpec& r = s.robots;
  o << "robots:\n";
  if (r.positions.empty()) {
    o << "  count: " << r.count << "\n  radius: " << fmt(r.radius) << "\n  start: " << list(r.start)
      << "\n  seed: " << r.seed << "\n  density: " << fmt(r.density) << "\n";
  } else {
    o << "  positions: " << quoted(r.positions) << "\n  radius: " << fmt(r.radius) << "\n";
  }
  o << "  max_speed: " << fmt(r.max_speed) << "\n";
  o << "goal:\n  position: " << list(s.goal.position)
    << "\n  radius: " << (s.goal.radius ? fmt(*s.goal.radius) : "auto") << "\n";
  o << "heuristic: " << to_string(s.heuristic) << "\nmode: " << to_string(s.mode)
    << "\nmax_steps: " << s.max_steps << "\n";
  o << "planner:\n  tail: " << to_string(s.planner.tail) << "\n  eta: " << fmt(s.planner.eta)
    << "\n  max_candidates: " << s.planner.max_candidates << "\n";
  if (s.events.empty()) {
    o << "events: []\n";
  } else {
    o << "events:\n";
    for (const auto& e : s.events) o << emit_event(e);
  }
  return o.str();
}

double auto_goal_radius(int dim, std::int64_t n, double R, double delta) {
  const double a = R - delta;
  const double count = static_cast<double>(std::max<std::int64_t>(n, 1));
  if (dim == 2) return a * std::sqrt(count * (std::sqrt(3.0) / 2.0) / std::numbers::pi) + a;
  // fcc/tetrahedral lattice: a^3 / sqrt(2) per robot.
  return a * std::cbrt(count / std::sqrt(2.0) * 3.0 / (4.0 * std::numbers::pi)) + a;
}

double goal_radius(const Scenario& s, std::int64_t n) {
  return s.goal.radius ? *s.goal.radius : auto_goal_radius(s.dim, n, s.radius, s.delta);
}

namespace {

World2 scaled(const World2& w, double k) {
  auto sc = [k](const Vec2& p) { return Vec2(p * k); };
  std::vector<Polygon> polys = w.obstacles();
  for (Polygon& poly : polys) {
    for (Vec2& v : poly.outer) v = sc(v);
    for (auto& h : poly.holes)
      for (Vec2& v : h) v = sc(v);
  }
  return World2::create({sc(w.bounds().min), sc(w.bounds().max)}, std::move(polys), w.source(),
                        w.occupied_fraction());
}

}  // namespace

ScenarioWorld load_world(const Scenario& s) {
  const MapSpec& m = s.map;
  switch (m.source) {
    case MapSource::Builtin: {
      GeneratorDef def{m.builtin, m.seed, m.scale};
      try {
        GeneratedMap g = generate(def);
        if (auto* g2 = std::get_if<Generated<2>>(&g))
          return {std::move(g2->world), {}, g2->attempts};
        auto& g3 = std::get<Generated<3>>(g);
        return {std::move(g3.world), {}, g3.attempts};
      } catch (const GeneratorError& e) {
        throw InputError(s.file, std::string("map: ") + e.what());
      }
    }
    case MapSource::MovingAi: {
      MovingAiOptions o;
      o.resolution = m.resolution;
      o.origin = Vec2(m.origin[0], m.origin[1]);
      MovingAiMap map = load_movingai(m.file, o);
      return {std::move(map.world), std::move(map.warnings), 0};
    }
    case MapSource::Ros: {
      RosMapOptions o;
      o.unknown_is_free = m.unknown == UnknownCells::Free;
      RosMap map = load_ros_map(m.file, o);
      RosWorld w = ros_map_to_world(map, o);
      if (m.scale != 1.0) return {scaled(w.world, m.scale), std::move(map.warnings), 0};
      return {std::move(w.world), std::move(map.warnings), 0};
    }
    case MapSource::Mesh: {
      MeshOptions o;
      if (!m.bounds_min.empty())
        o.bounds = Aabb3{Vec3(m.bounds_min[0], m.bounds_min[1], m.bounds_min[2]),
                         Vec3(m.bounds_max[0], m.bounds_max[1], m.bounds_max[2])};
      MeshWorld w = load_mesh(m.file, o);
      return {std::move(w.world), std::move(w.warnings), 0};
    }
    case MapSource::OctoMap: {
      OctoMapOptions o;
      if (!m.bounds_min.empty())
        o.bounds = Aabb3{Vec3(m.bounds_min[0], m.bounds_min[1], m.bounds_min[2]),
                         Vec3(m.bounds_max[0], m.bounds_max[1], m.bounds_max[2])};
      o.unknown_is_free = m.unknown == UnknownCells::Free;
      OctoMapWorld w = load_octomap(m.file, o);
      return {std::move(w.world), std::move(w.warnings), 0};
    }
    case MapSource::WorldJson: {
      AnyWorld w = read_world_json(m.file);
      const int d = std::holds_alternative<World2>(w) ? 2 : 3;
      if (d != s.dim)
        throw InputError(s.file, "dim: is " + std::to_string(s.dim) + " but " + m.file +
                                     " holds a " + std::to_string(d) + "D world");
      if (auto* w2 = std::get_if<World2>(&w)) return {std::move(*w2), {}, 0};
      return {std::move(std::get<World3>(w)), {}, 0};
    }
  }
  throw InputError(s.file, "map: unsupported source");
}

std::vector<std::vector<double>> load_robot_positions(const Scenario& s) {
  if (s.robots.positions.empty()) return {};
  const PointSet pts = read_points_csv(s.robots.positions);
  if (pts.dim != s.dim)
    throw InputError(s.robots.positions, 1,
                     "expected " + std::to_string(s.dim) + "D positions (dim of " + s.file +
                         "), got " + std::to_string(pts.dim) + "D");
  std::vector<std::vector<double>> out;
  for (const auto& p : pts.p2) out.push_back({p.x(), p.y()});
  for (const auto& p : pts.p3) out.push_back({p.x(), p.y(), p.z()});
  return out;
}

}  // namespace ripsnav

namespace ripsnav {

InputError scenario_error(const Scenario& s, std::string_view key, const std::string& message) {
  // The key itself, else its closest written parent ("robots.start" -> "robots").
  for (std::string_view k = key; !k.empty();) {
    for (const auto& [name, at] : s.marks.at)
      if (name == k) return InputError(s.file, at[0], at[1], message);
    const std::size_t dot = k.rfind('.');
    k = dot == std::string_view::npos ? std::string_view() : k.substr(0, dot);
  }
  return InputError(s.file, message);
}

namespace {

std::string point_text(const std::vector<double>& p) {
  std::string out = "(";
  for (std::size_t i = 0; i < p.size(); ++i) out += (i ? ", " : "") + fmt(p[i]);
  return out + ")";
}

bool free_at(const ScenarioWorld& w, const std::vector<double>& p) {
  if (const auto* w2 = std::get_if<World2>(&w.world))
    return p.size() == 2 && w2->in_free_space(Vec2(p[0], p[1]));
  const auto& w3 = std::get<World3>(w.world);
  return p.size() == 3 && w3.in_free_space(Vec3(p[0], p[1], p[2]));
}

}  // namespace

void check_against_world(const Scenario& s, const ScenarioWorld& w) {
  const int d = std::holds_alternative<World2>(w.world) ? 2 : 3;
  if (d != s.dim)
    throw scenario_error(
        s, "map",
        "map: holds a " + std::to_string(d) + "D world but dim is " + std::to_string(s.dim));
  const std::string where = " is not in the free space of the map";
  if (s.robots.positions.empty()) {
    if (!free_at(w, s.robots.start))
      throw scenario_error(s, "robots.start",
                           "robots.start: " + point_text(s.robots.start) + where);
  } else {
    const auto pts = load_robot_positions(s);
    for (std::size_t i = 0; i < pts.size(); ++i)
      if (!free_at(w, pts[i]))
        throw scenario_error(
            s, "robots.positions",
            "robots.positions: robot " + std::to_string(i) + " at " + point_text(pts[i]) + where);
  }
  if (!free_at(w, s.goal.position))
    throw scenario_error(s, "goal.position",
                         "goal.position: " + point_text(s.goal.position) + where);
  for (std::size_t i = 0; i < s.events.size(); ++i) {
    const std::string key = "events[" + std::to_string(i) + "]";
    if (const auto* g = std::get_if<GoalEvent>(&s.events[i])) {
      if (!free_at(w, g->position))
        throw scenario_error(s, key, key + ".goal.position: " + point_text(g->position) + where);
    } else if (const auto* in = std::get_if<InsertEvent>(&s.events[i])) {
      for (std::size_t k = 0; k < in->positions.size(); ++k)
        if (!free_at(w, in->positions[k]))
          throw scenario_error(s, key,
                               key + ".insert.positions[" + std::to_string(k) +
                                   "]: " + point_text(in->positions[k]) + where);
    }
  }
}

}  // namespace ripsnav
