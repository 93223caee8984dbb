// ripsnav complex --points FILE --radius R [--delta D] [--goal X,Y[,Z]]
// Prints one JSON object: the Rips d-skeleton, the fences with their virtual nodes and, with
// --goal, the frontier (the virtual node nearest the goal under the CandidateKey order).
#include <CLI/CLI.hpp>
#include <cmath>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "cli/commands.hpp"
#include "cli/json_out.hpp"
#include "maps/input_error.hpp"
#include "maps/points_csv.hpp"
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

template <int D>
std::string complex_json(std::span<const Vec<D>> pts, double R, double delta,
                         const std::optional<Vec<D>>& goal) {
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
  w.end_object();
  return w.str() + "\n";
}

template <int D>
std::string run_dim(const ComplexOptions& o, const std::vector<Vec<D>>& pts, double R,
                    double delta) {
  std::optional<Vec<D>> goal;
  if (o.has_goal) goal = parse_goal<D>(o.goal, o.points);
  return complex_json<D>(pts, R, delta, goal);
}

int run_complex(const ComplexOptions& o) {
  // Options first (cheap), then the file, then checks that need the file's dimension.
  const double R = parse_radius(o.radius);
  const double delta = parse_delta(o.delta, R);
  const PointSet ps = read_points_csv(o.points);
  write_stdout(ps.dim == 2 ? run_dim<2>(o, ps.p2, R, delta) : run_dim<3>(o, ps.p3, R, delta));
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
  return {app, [opts] { return run_complex(*opts); }};
}

}  // namespace ripsnav::cli
