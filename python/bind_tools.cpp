// ripsnav.complex(), ripsnav.certify() and ripsnav.certify_step(): the Rips complex of a point
// set (topology/complex_report.hpp, what `ripsnav complex` prints), the certificate of a run
// folder (coordination/mission/check_run.hpp, what `ripsnav check` runs) and of one step of any
// algorithm (coordination/mission/certificate.hpp).
#include "coordination/mission/certificate.hpp"
#include "coordination/mission/check_run.hpp"
#include "maps/scenario.hpp"
#include "python/bind_common.hpp"
#include "python/world_handle.hpp"
#include "topology/complex_report.hpp"

namespace ripsnav::py_bind {
namespace {

template <std::size_t K>
py::array simplex_array(const std::vector<std::array<int, K>>& s) {
  std::vector<int> v;
  v.reserve(s.size() * K);
  for (const auto& a : s) v.insert(v.end(), a.begin(), a.end());
  return readonly_ints(v, {static_cast<py::ssize_t>(s.size()), static_cast<py::ssize_t>(K)});
}

template <int D>
py::array points_array(const std::vector<Vec<D>>& p) {
  std::vector<double> v;
  for (const Vec<D>& x : p)
    for (int d = 0; d < D; ++d) v.push_back(x[d]);
  return readonly_array(v, {static_cast<py::ssize_t>(p.size()), D});
}

double positive(double v, const char* what) {
  if (!(v > 0.0) || !std::isfinite(v)) throw InputError(what, "expected a finite number > 0");
  return v;
}

template <int D>
py::dict complex_dim(const py::handle& points, double R, double delta, const py::object& goal,
                     WorldHandle* world, double body_radius) {
  const std::vector<Vec<D>> pts = points_of<D>(points, "points");
  std::optional<Vec<D>> g;
  if (!goal.is_none()) g = point_of<D>(goal, "goal");
  const WorldOf<D>* w = nullptr;
  if (world != nullptr) {
    if (world->dim() != D)
      throw InputError("world", "is a " + std::to_string(world->dim()) + "D world, but points are " +
                                    std::to_string(D) + "D");
    w = &world->get<D>();
    for (std::size_t i = 0; i < pts.size(); ++i)
      if (!w->in_free_space(pts[i]))
        throw InputError("points", "robot " + std::to_string(i) + " is not in the free space of world");
  }
  ComplexReport<D> rep;
  {
    py::gil_scoped_release nogil;
    rep = complex_report<D>(pts, R, delta, g, w, body_radius);
  }
  py::dict out;
  out["dim"] = D;
  out["radius"] = R;
  out["delta"] = delta;
  out["vertices"] = rep.vertices;
  out["edges"] = simplex_array(rep.edges);
  out["triangles"] = simplex_array(rep.triangles);
  if constexpr (D == 3) out["tetrahedra"] = simplex_array(rep.tetrahedra);
  py::list simplices;  // as `ripsnav complex` lists them: vertices, edges, triangles, tetrahedra
  for (int i = 0; i < rep.vertices; ++i) simplices.append(py::make_tuple(i));
  for (const auto& s : rep.edges) simplices.append(py::make_tuple(s[0], s[1]));
  for (const auto& s : rep.triangles) simplices.append(py::make_tuple(s[0], s[1], s[2]));
  for (const auto& s : rep.tetrahedra) simplices.append(py::make_tuple(s[0], s[1], s[2], s[3]));
  out["simplices"] = simplices;
  py::list fences;
  for (const auto& f : rep.fences) {
    py::dict d;
    d["simplex"] = std::vector<int>(f.simplex.begin(), f.simplex.end());
    d["virtual_nodes"] = points_array<D>(f.nodes);
    fences.append(d);
  }
  out["fences"] = fences;
  if (g) {
    if (rep.frontier) {
      py::dict fr;
      fr["simplex"] = std::vector<int>(rep.frontier->simplex.begin(), rep.frontier->simplex.end());
      fr["node"] = readonly_array(std::span<const double>(rep.frontier->node.data(), D), {D});
      out["frontier"] = fr;
    } else {
      out["frontier"] = py::none();
    }
  }
  if (w != nullptr) {
    out["body_radius"] = body_radius;
    out["communication_edges"] = simplex_array(rep.edges);
    out["sensing_edges"] = simplex_array(rep.sensing_edges);
  }
  return out;
}

py::dict violation_dict(bool clean, const Violation& v) {
  py::dict d;
  d["ok"] = clean;
  d["kind"] = clean ? py::object(py::none()) : py::object(py::str(to_string(v.kind)));
  d["step"] = v.step;
  d["robots"] = clean ? std::vector<int>{} : v.robots;
  d["detail"] = clean ? std::string() : v.detail;
  return d;
}

template <int D>
std::vector<Move<D>> moves_of(const py::dict& m) {
  for (const char* k : {"robot", "from", "to", "t_start", "t_end"})
    if (!m.contains(k))
      throw InputError("moves", std::string("expected the key '") + k +
                                    "' (robot, from, to, t_start, t_end: a StepResult has them)");
  const auto robot = py::array_t<long long, py::array::c_style | py::array::forcecast>::ensure(m["robot"]);
  const std::vector<Vec<D>> from = points_of<D>(m["from"], "moves['from']");
  const std::vector<Vec<D>> to = points_of<D>(m["to"], "moves['to']");
  const F64 t0 = F64::ensure(m["t_start"]), t1 = F64::ensure(m["t_end"]);
  const std::size_t k = from.size();
  if (!robot || robot.ndim() != 1 || !t0 || !t1 || t0.ndim() != 1 || t1.ndim() != 1 ||
      static_cast<std::size_t>(robot.shape(0)) != k || to.size() != k ||
      static_cast<std::size_t>(t0.shape(0)) != k || static_cast<std::size_t>(t1.shape(0)) != k)
    throw InputError("moves", "expected robot, t_start, t_end of shape (k,) and from, to of shape (k, " +
                                  std::to_string(D) + ") with the same k");
  std::vector<Move<D>> out(k);
  for (std::size_t i = 0; i < k; ++i) {
    out[i].robot = static_cast<int>(robot.data()[i]);
    out[i].from = from[i];
    out[i].to = to[i];
    out[i].t_start = t0.data()[i];
    out[i].t_end = t1.data()[i];
  }
  return out;
}

template <int D>
py::dict certify_step_dim(WorldHandle& w, const py::handle& before, const py::dict& moves,
                          const py::handle& after, double R, double r, double max_speed) {
  const std::vector<Vec<D>> b = points_of<D>(before, "before"), a = points_of<D>(after, "after");
  if (a.size() != b.size()) throw InputError("after", "expected as many robots as before");
  const std::vector<Move<D>> mv = moves_of<D>(moves);
  const CertDef def{positive(R, "R"), positive(r, "r"), positive(max_speed, "max_speed")};
  CertificateResult res;
  {
    py::gil_scoped_release nogil;
    res = certify_step<D>(w.get<D>(), def, 1, b, mv, a);
  }
  return violation_dict(res.ok(), res.violation);
}

}  // namespace

void bind_tools(py::module_& m) {
  m.def(
      "complex",
      [](const py::object& points, double radius, double delta, const py::object& goal,
         WorldHandle* world, std::optional<double> body_radius) {
        positive(radius, "radius");
        if (!(delta > 0.0 && delta < radius / 2))
          throw InputError("delta", "expected a number in (0, radius/2)");
        if ((world != nullptr) != body_radius.has_value())
          throw InputError("body_radius", "world and body_radius go together");
        const double r = body_radius ? positive(*body_radius, "body_radius") : 0.0;
        const int cols = columns_of(points);
        if (cols == 2) return complex_dim<2>(points, radius, delta, goal, world, r);
        if (cols == 3) return complex_dim<3>(points, radius, delta, goal, world, r);
        throw InputError("points", "expected an array of shape (N, 2) or (N, 3)");
      },
      py::arg("points"), py::arg("radius"), py::arg("delta") = 0.5, py::arg("goal") = py::none(),
      py::arg("world") = nullptr, py::arg("body_radius") = py::none(),
      "The Rips complex of points (N, 2 or 3) at radius R, as `ripsnav complex` prints it: "
      "simplices (tuples), edges/triangles/tetrahedra (int64 arrays), fences with their virtual "
      "nodes (positive side first), with goal the frontier, with world and body_radius the "
      "communication and sensing edges.");
  m.def(
      "certify",
      [](const std::string& dir, bool per_component) {
        RunCheck c;
        {
          py::gil_scoped_release nogil;
          c = check_run_folder(dir, per_component);
        }
        py::dict d = violation_dict(c.clean, c.violation);
        d["steps"] = c.steps;
        d["robots"] = c.robots;
        d["line"] = c.line.substr(0, c.line.find('\n'));
        if (!c.clean) d["violation_robots"] = c.violation.robots;
        return d;
      },
      py::arg("run_dir"), py::arg("per_component") = false,
      "Re-verifies a run folder step by step with the certificate, as `ripsnav check` does: a "
      "dict with ok, steps, robots, line (the check's line) and, for a violation, kind, step, "
      "detail and violation_robots. InputError for a missing or malformed file.");
  m.def(
      "certify_step",
      [](WorldHandle& w, const py::object& before, const py::dict& moves, const py::object& after,
         double R, double r, double max_speed) {
        return w.dim() == 2 ? certify_step_dim<2>(w, before, moves, after, R, r, max_speed)
                            : certify_step_dim<3>(w, before, moves, after, R, r, max_speed);
      },
      py::arg("world"), py::arg("before"), py::arg("moves"), py::arg("after"), py::arg("R"),
      py::arg("r"), py::arg("max_speed") = 1.0,
      "Certifies one step of any algorithm: before/after (N, dim) positions, moves a dict of "
      "robot (k,), from/to (k, dim), t_start/t_end (k,) (the timed schedule, seconds). A dict "
      "with ok, kind, robots, detail (the first violation in the certificate's order).");
}

}  // namespace ripsnav::py_bind
