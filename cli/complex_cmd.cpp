// ripsnav complex --points FILE --radius R [--delta D] [--goal X,Y[,Z]]
//                 [--map FILE_OR_BUILTIN [--map-seed S] --body-radius r]
// Prints one JSON object: the Rips d-skeleton, the fences with their virtual nodes and, with
// --goal, the frontier (the virtual node nearest the goal under the CandidateKey order). With
// --map also the communication edges and the sensing edges (line of sight in that world, robot
// bodies of radius r occluding, geometry/sensing.hpp).
#include <CLI/CLI.hpp>
#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <variant>
#include <vector>

#include "cli/commands.hpp"
#include "cli/json_out.hpp"
#include "geometry/world.hpp"
#include "maps/named_world.hpp"
#include "maps/input_error.hpp"
#include "maps/points_csv.hpp"
#include "maps/scenario.hpp"
#include "topology/complex_report.hpp"

namespace ripsnav::cli {
namespace {

constexpr const char* kDefaultDelta = "0.5";

struct ComplexOptions {
  std::string points;
  std::string radius;
  std::string delta = kDefaultDelta;
  std::string goal;
  bool has_goal = false;
  std::string map;  // built-in name or map file
  bool has_map = false;
  std::optional<std::uint64_t> map_seed;
  std::string body_radius;
  bool has_body_radius = false;
};

std::string quote_arg(const std::string& s) { return "'" + s + "'"; }

double parse_radius(const std::string& text) {
  const ParsedNumber n = parse_number(text);
  if (!n.ok() || !(n.value > 0.0)) {
    throw InputError("--radius", "expected a finite number > 0, got " + quote_arg(text));
  }
  return n.value;
}

double parse_delta(const std::string& text, double R) {
  const ParsedNumber n = parse_number(text);
  if (n.ok() && n.value > 0.0 && n.value < R / 2) return n.value;
  std::string msg =
      "expected a number in (0, R/2) = (0, " + format_double(R / 2) + "), got " + quote_arg(text);
  if (text == kDefaultDelta) msg += " (the default; pass a smaller --delta)";
  throw InputError("--delta", msg);
}

double parse_body_radius(const std::string& text) {
  const ParsedNumber n = parse_number(text);
  if (!n.ok() || !(n.value > 0.0)) {
    throw InputError("--body-radius", "expected a finite number > 0, got " + quote_arg(text));
  }
  return n.value;
}

// Shortest round-trip text, for messages.
std::string short_double(double v) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

// The world of --map (maps/named_world.hpp); it must have the points file's dimension.
ScenarioWorld load_map(const ComplexOptions& o, int dim) {
  NamedWorldDef def;
  def.seed = o.map_seed;
  def.dim = dim;
  def.wanted_by = o.points;
  return load_named_world(o.map, def);
}

// Parses "X,Y" or "X,Y,Z"; the count must match the points file's dimension.
template <int D>
Vec<D> parse_goal(const std::string& text, const std::string& points_file) {
  static constexpr const char* kNames[] = {"X", "Y", "Z"};
  std::vector<std::string> fields;
  std::size_t start = 0;
  for (;;) {
    const std::size_t comma = text.find(',', start);
    fields.push_back(text.substr(start, comma - start));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  if (static_cast<int>(fields.size()) != D) {
    throw InputError("--goal", "expected " + std::to_string(D) + " comma-separated numbers " +
                                   (D == 2 ? "X,Y" : "X,Y,Z") + " (" + points_file + " is " +
                                   std::to_string(D) + "D), got " + quote_arg(text));
  }
  Vec<D> g;
  for (int k = 0; k < D; ++k) {
    const ParsedNumber n = parse_number(fields[k]);
    if (!n.ok()) {
      throw InputError("--goal", std::string("expected a finite number for ") + kNames[k] +
                                     ", got " + quote_arg(fields[k]));
    }
    g[k] = n.value;
  }
  return g;
}

// The sensing part of the output: a world and the robots' body radius.
template <int D>
struct SensingInput {
  const WorldOf<D>* world = nullptr;
  double body_radius = 0.0;
};

template <int D>
std::string complex_json(std::span<const Vec<D>> pts, double R, double delta,
                         const std::optional<Vec<D>>& goal, const SensingInput<D>& sensing) {
  const ComplexReport<D> rep =
      complex_report<D>(pts, R, delta, goal, sensing.world, sensing.body_radius);
  JsonWriter w;
  w.begin_object();
  w.key("dim").value(D);
  w.key("radius").value(R);
  w.key("delta").value(delta);
  w.key("simplices").begin_array();
  for (int i = 0; i < rep.vertices; ++i) w.begin_array().value(i).end_array();
  for (const auto& s : rep.edges) w.ints(s);
  for (const auto& s : rep.triangles) w.ints(s);
  for (const auto& s : rep.tetrahedra) w.ints(s);
  w.end_array();
  w.key("fences").begin_array();
  for (const auto& f : rep.fences) {
    w.begin_object().key("simplex").ints(f.simplex);
    w.key("virtual_nodes").begin_array();
    for (const Vec<D>& p : f.nodes) w.point(p);  // positive side first (documented order)
    w.end_array().end_object();
  }
  w.end_array();
  if (goal) {
    w.key("frontier");
    if (rep.frontier) {
      w.begin_object().key("simplex").ints(rep.frontier->simplex).key("node").point(rep.frontier->node);
      w.end_object();
    } else {
      w.null();
    }
  }
  if (sensing.world != nullptr) {
    w.key("body_radius").value(sensing.body_radius);
    w.key("communication_edges").begin_array();
    for (const auto& e : rep.edges) w.ints(e);
    w.end_array();
    w.key("sensing_edges").begin_array();
    for (const auto& e : rep.sensing_edges) w.ints(e);
    w.end_array();
  }
  w.end_object();
  return w.str() + "\n";
}

template <int D>
std::string run_dim(const ComplexOptions& o, const std::vector<Vec<D>>& pts, double R, double delta,
                    double body_radius) {
  std::optional<Vec<D>> goal;
  if (o.has_goal) goal = parse_goal<D>(o.goal, o.points);
  if (!o.has_map) return complex_json<D>(pts, R, delta, goal, {});
  const ScenarioWorld sw = load_map(o, D);
  const auto& world = std::get<WorldOf<D>>(sw.world);
  for (std::size_t i = 0; i < pts.size(); ++i) {
    if (world.in_free_space(pts[i])) continue;
    std::string at = "(";
    for (int k = 0; k < D; ++k) at += (k ? ", " : "") + short_double(pts[i][k]);
    throw InputError(o.points, "robot " + std::to_string(i) + " at " + at +
                                   ") is not in the free space of --map " + quote_arg(o.map));
  }
  std::string out = complex_json<D>(pts, R, delta, goal, {&world, body_radius});
  for (const auto& w : sw.warnings) std::fprintf(stderr, "warning: %s\n", w.c_str());
  return out;
}

int run_complex(const ComplexOptions& o) {
  // Options first (cheap), then the file, then checks that need the file's dimension, then the
  // map.
  const double R = parse_radius(o.radius);
  const double delta = parse_delta(o.delta, R);
  double body_radius = 0.0;
  if (!o.has_map) {
    if (o.has_body_radius) throw InputError("--body-radius", "applies only with --map");
    if (o.map_seed) throw InputError("--map-seed", "applies only with --map");
  } else {
    if (!o.has_body_radius)
      throw InputError("--map", "needs --body-radius r (the robots' body radius, > 0)");
    body_radius = parse_body_radius(o.body_radius);
  }
  const PointSet ps = read_points_csv(o.points);
  write_stdout(ps.dim == 2 ? run_dim<2>(o, ps.p2, R, delta, body_radius)
                           : run_dim<3>(o, ps.p3, R, delta, body_radius));
  return 0;
}

}  // namespace

Command register_complex(CLI::App& parent) {
  auto opts = std::make_shared<ComplexOptions>();
  CLI::App* app = parent.add_subcommand(
      "complex", "Print the Rips complex, fences, virtual nodes (and frontier) as JSON");
  app->add_option("--points", opts->points, "CSV of robot positions (header x,y or x,y,z)")
      ->required();
  app->add_option("--radius", opts->radius, "communication radius R > 0")->required();
  app->add_option("--delta", opts->delta, "virtual-node margin, in (0, R/2); default 0.5");
  app->add_option("--goal", opts->goal, "goal X,Y or X,Y,Z: also print the frontier")
      ->each([opts](const std::string&) { opts->has_goal = true; });
  app->add_option("--map", opts->map,
                  "built-in map name or map file (.map .yaml .off .obj .stl .json .bt): also "
                  "print communication and sensing edges")
      ->each([opts](const std::string&) { opts->has_map = true; });
  app->add_option("--map-seed", opts->map_seed, "built-in map seed (default 1)");
  app->add_option("--body-radius", opts->body_radius, "robot body radius r > 0 (with --map)")
      ->each([opts](const std::string&) { opts->has_body_radius = true; });
  return {app, [opts] { return run_complex(*opts); }};
}

}  // namespace ripsnav::cli
