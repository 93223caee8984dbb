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
#include "geometry/sensing.hpp"
#include "geometry/world.hpp"
#include "maps/generators.hpp"
#include "maps/input_error.hpp"
#include "maps/points_csv.hpp"
#include "maps/scenario.hpp"
#include "maps/world_json.hpp"
#include "topology/fences.hpp"
#include "topology/order.hpp"
#include "topology/rips.hpp"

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

// The world of --map: a built-in generator name (seed --map-seed, default 1; a name wins over a
// file of that name), else a map file read by the scenario's loaders (maps/scenario.hpp) with
// every option at its default. `dim` is the points file's dimension; the map must have it.
ScenarioWorld load_map(const ComplexOptions& o, int dim) {
  auto mismatch = [&](int map_dim, const std::string& what) {
    return InputError("--map", what + " is a " + std::to_string(map_dim) + "D map, but " +
                                   o.points + " holds " + std::to_string(dim) + "D points");
  };
  Scenario s;
  s.file = "--map";
  s.dim = dim;
  if (const auto info = find_builtin(o.map)) {
    if (info->dim != dim) throw mismatch(info->dim, "built-in " + quote_arg(o.map));
    s.map.source = MapSource::Builtin;
    s.map.builtin = o.map;
    s.map.seed = o.map_seed.value_or(1);
    return load_world(s);
  }
  const std::optional<MapSource> source = map_source_of_file(o.map);
  if (!source) {
    std::string names;
    for (const auto& b : builtin_maps()) (names += names.empty() ? "" : ", ") += b.name;
    throw InputError("--map", "expected a built-in map (" + names +
                                  ") or a map file (.map, .yaml, .yml, .off, .obj, .stl, .json, "
                                  ".bt), got " +
                                  quote_arg(o.map));
  }
  if (o.map_seed)
    throw InputError("--map-seed",
                     "only built-in maps have a seed; " + quote_arg(o.map) + " is a map file");
  if (*source == MapSource::WorldJson) {
    AnyWorld w = read_world_json(o.map);
    const int d = std::holds_alternative<World2>(w) ? 2 : 3;
    if (d != dim) throw mismatch(d, quote_arg(o.map));
    if (auto* w2 = std::get_if<World2>(&w)) return {std::move(*w2), {}, 0};
    return {std::move(std::get<World3>(w)), {}, 0};
  }
  const int file_dim = *source == MapSource::Mesh || *source == MapSource::OctoMap ? 3 : 2;
  if (file_dim != dim) throw mismatch(file_dim, quote_arg(o.map) + " (" + to_string(*source) + ")");
  s.map.source = *source;
  s.map.file = o.map;
  return load_world(s);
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

// Euclidean distance, summed in coordinate order so that it is reproducible bit for bit.
template <int D>
double distance(const Vec<D>& a, const Vec<D>& b) {
  double s = 0.0;
  for (int k = 0; k < D; ++k) {
    const double d = a[k] - b[k];
    s += d * d;
  }
  return std::sqrt(s);
}

template <int D>
struct Frontier {
  CandidateKey key;
  std::array<int, D> simplex;
  Vec<D> node;
};

template <int D>
void consider(std::optional<Frontier<D>>& best, const Fence<D>& f, Side side,
              const VirtualNode<D>& vn, const Vec<D>& goal) {
  CandidateKey k;
  k.key = distance<D>(vn.p, goal);
  k.kind = 0;
  for (int i = 0; i < D; ++i) k.simplex[i] = f.simplex[i];
  k.side = static_cast<std::int8_t>(to_int(side));
  if (!best || k < best->key) best = Frontier<D>{k, f.simplex, vn.p};
}

template <int D>
void write_simplices(JsonWriter& w, const RipsComplex<D>& cx) {
  w.key("simplices").begin_array();
  for (int i = 0; i < cx.num_vertices(); ++i) w.begin_array().value(i).end_array();
  for (const auto& s : cx.edges()) w.ints(s);
  for (const auto& s : cx.triangles()) w.ints(s);
  if constexpr (D == 3) {
    for (const auto& s : cx.tetrahedra()) w.ints(s);
  }
  w.end_array();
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
  const RipsComplex<D> cx = RipsComplex<D>::build(pts, R);
  const std::vector<Fence<D>> fences = find_fences<D>(cx, pts, R, delta);

  JsonWriter w;
  w.begin_object();
  w.key("dim").value(D);
  w.key("radius").value(R);
  w.key("delta").value(delta);
  write_simplices<D>(w, cx);

  std::optional<Frontier<D>> best;
  w.key("fences").begin_array();
  for (const Fence<D>& f : fences) {
    w.begin_object().key("simplex").ints(f.simplex);
    w.key("virtual_nodes").begin_array();
    // Positive side first, then negative (documented output order).
    const std::pair<Side, const VirtualNode<D>*> sides[] = {
        {Side::Positive, f.outer_positive ? &f.node_positive : nullptr},
        {Side::Negative, f.outer_negative ? &f.node_negative : nullptr}};
    for (const auto& [side, vn] : sides) {
      if (vn == nullptr || !vn->ok()) continue;
      w.point(vn->p);
      if (goal) consider<D>(best, f, side, *vn, *goal);
    }
    w.end_array().end_object();
  }
  w.end_array();

  if (goal) {
    w.key("frontier");
    if (best) {
      w.begin_object().key("simplex").ints(best->simplex).key("node").point(best->node);
      w.end_object();
    } else {
      w.null();
    }
  }
  if (sensing.world != nullptr) {
    // Rips edges are exactly the pairs within R (exact `within`), i < j, lexicographic.
    const auto& comm = cx.edges();
    SensingScene<D> scene(*sensing.world, sensing.body_radius);
    scene.update_robots(pts);
    std::vector<Edge> seen = scene.sensing_edges(comm);
    std::sort(seen.begin(), seen.end());  // already in input order; the output promises sorted
    w.key("body_radius").value(sensing.body_radius);
    w.key("communication_edges").begin_array();
    for (const auto& e : comm) w.ints(e);
    w.end_array();
    w.key("sensing_edges").begin_array();
    for (const auto& e : seen) w.ints(e);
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
