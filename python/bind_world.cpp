// ripsnav.World and ripsnav.load_world(): a world's bounds and obstacles as numpy arrays, and the
// exact body / motion / sight tests the planner and the certificate use.
#include "maps/generators.hpp"
#include "maps/named_world.hpp"
#include "python/bind_common.hpp"
#include "python/world_handle.hpp"

namespace ripsnav::py_bind {
namespace {

py::array ring_array(const std::vector<Vec2>& ring) {
  std::vector<double> v;
  for (const Vec2& p : ring) v.insert(v.end(), {p[0], p[1]});
  return readonly_array(v, {static_cast<py::ssize_t>(ring.size()), 2});
}

py::array bounds_array(const WorldHandle& w) {
  std::vector<double> v;
  if (w.dim() == 2) {
    const Aabb2& b = w.get<2>().bounds();
    v = {b.min[0], b.min[1], b.max[0], b.max[1]};
    return readonly_array(v, {2, 2});
  }
  const Aabb3& b = w.get<3>().bounds();
  v = {b.min[0], b.min[1], b.min[2], b.max[0], b.max[1], b.max[2]};
  return readonly_array(v, {2, 3});
}

double body_radius(double r, const char* what) {
  if (!(r >= 0.0) || !std::isfinite(r)) throw InputError(what, "expected a finite radius >= 0");
  return r;
}

template <int D>
bool fits(WorldHandle& w, const py::handle& p, double r) {
  const Vec<D> x = point_of<D>(p, "p");
  return w.env<D>(body_radius(r, "r")).body_fits(x);
}
template <int D>
bool clear(WorldHandle& w, const py::handle& a, const py::handle& b, double r) {
  const Vec<D> x = point_of<D>(a, "a"), y = point_of<D>(b, "b");
  return w.env<D>(body_radius(r, "r")).swept_clear(x, y);
}
template <int D>
bool sees(WorldHandle& w, const py::handle& a, const py::handle& b) {
  const Vec<D> x = point_of<D>(a, "a"), y = point_of<D>(b, "b");
  return w.env<D>(0.0).sight_clear(x, y);
}
template <int D>
bool free(WorldHandle& w, const py::handle& p) {
  return w.get<D>().in_free_space(point_of<D>(p, "p"));
}

}  // namespace

void bind_world(py::module_& m) {
  py::class_<WorldHandle>(m, "World",
                          "A loaded world: bounds plus obstacles (polygons in 2D, a triangle "
                          "soup in 3D). Every test is exact (README, Exactness).")
      .def_property_readonly("dim", &WorldHandle::dim, "2 or 3.")
      .def_property_readonly("bounds", &bounds_array,
                             "float64 array (2, dim): row 0 the lower corner, row 1 the upper.")
      .def_property_readonly(
          "source", [](const WorldHandle& w) {
            return w.dim() == 2 ? w.get<2>().source() : w.get<3>().source();
          },
          "Where the world came from (world.json's source).")
      .def_property_readonly(
          "obstacles",
          [](const WorldHandle& w) {
            py::list out;
            if (w.dim() == 2) {
              for (const Polygon& poly : w.get<2>().obstacles()) out.append(ring_array(poly.outer));
              return py::object(out);
            }
            const auto& tris = w.get<3>().triangles();
            std::vector<double> v;
            for (const Triangle3& t : tris)
              for (const Vec3& p : t) v.insert(v.end(), {p[0], p[1], p[2]});
            return py::object(readonly_array(v, {static_cast<py::ssize_t>(tris.size()), 3, 3}));
          },
          "2D: a list of float64 arrays (k, 2), each obstacle's outer ring (CCW); 3D: a float64 "
          "array (T, 3, 3) of triangles.")
      .def_property_readonly(
          "holes",
          [](const WorldHandle& w) {
            py::list out;
            if (w.dim() == 2)
              for (const Polygon& poly : w.get<2>().obstacles()) {
                py::list h;
                for (const auto& ring : poly.holes) h.append(ring_array(ring));
                out.append(h);
              }
            return out;
          },
          "2D: per obstacle, the list of its holes (CW rings); 3D: empty.")
      .def_property_readonly("warnings", [](const WorldHandle& w) { return w.world->warnings; },
                             "The loader's notes (e.g. a map's unknown cells).")
      .def("free",
           [](WorldHandle& w, const py::handle& p) { return w.dim() == 2 ? free<2>(w, p) : free<3>(w, p); },
           py::arg("p"), "p lies in the closed bounds and in no obstacle.")
      .def("fits",
           [](WorldHandle& w, const py::handle& p, double r) {
             return w.dim() == 2 ? fits<2>(w, p, r) : fits<3>(w, p, r);
           },
           py::arg("p"), py::arg("r"),
           "A body of radius r at p lies inside the bounds and keeps >= r from every obstacle.")
      .def("clear",
           [](WorldHandle& w, const py::handle& a, const py::handle& b, double r) {
             return w.dim() == 2 ? clear<2>(w, a, b, r) : clear<3>(w, a, b, r);
           },
           py::arg("a"), py::arg("b"), py::arg("r"),
           "A body of radius r moving along a->b keeps >= r from every obstacle and stays in "
           "bounds.")
      .def("sees",
           [](WorldHandle& w, const py::handle& a, const py::handle& b) {
             return w.dim() == 2 ? sees<2>(w, a, b) : sees<3>(w, a, b);
           },
           py::arg("a"), py::arg("b"), "The segment a-b touches no obstacle (sight line).")
      .def("__repr__", [](const WorldHandle& w) {
        return "<ripsnav.World " + std::to_string(w.dim()) + "D>";
      });

  m.def(
      "builtin_maps",
      [] {
        std::vector<std::pair<std::string, int>> out;
        for (const BuiltinInfo& b : builtin_maps()) out.emplace_back(std::string(b.name), b.dim);
        return out;
      },
      "The built-in map generators as (name, dim) pairs.");
  m.def(
      "_load_world",
      [](const std::string& map, std::optional<std::uint64_t> seed) {
        NamedWorldDef def;
        def.seed = seed;
        def.map_label = "load_world";
        def.seed_label = "seed";
        std::shared_ptr<const ScenarioWorld> w;
        {
          py::gil_scoped_release nogil;
          w = std::make_shared<const ScenarioWorld>(load_named_world(map, def));
        }
        return std::make_unique<WorldHandle>(std::move(w));
      },
      py::arg("map"), py::arg("seed") = py::none(),
      "A world by name: a built-in map (thesis-dense, ..., with `seed`, default 1) or a map "
      "file (.map .yaml .yml .off .obj .stl .json .bt) with its loader's defaults. For the "
      "loaders' options, write a scenario and use Scenario.world().");
  m.def(
      "_scenario_world",
      [](const Scenario& s) {
        std::shared_ptr<const ScenarioWorld> w;
        {
          py::gil_scoped_release nogil;
          w = std::make_shared<const ScenarioWorld>(load_world(s));
        }
        return std::make_unique<WorldHandle>(std::move(w));
      },
      py::arg("scenario"));
}

}  // namespace ripsnav::py_bind
