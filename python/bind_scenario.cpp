// ripsnav.Scenario: a parsed scenario (maps/scenario.hpp), from a YAML file or from the YAML text
// the pure-Python layer writes for a dict.
#include <yaml-cpp/yaml.h>

#include <charconv>

#include "coordination/mission/session.hpp"  // scenario_name
#include "maps/map_text.hpp"
#include "maps/points_csv.hpp"
#include "maps/scenario.hpp"
#include "python/bind_common.hpp"

namespace ripsnav::py_bind {
namespace {

// A YAML scalar as Python reads it: an integer literal, a number, else a string.
py::object scalar_of(const YAML::Node& n) {
  const std::string& s = n.Scalar();
  if (n.Tag() != "!") {
    if (const auto i = maptext::parse_int(s)) return py::int_(*i);
    const ParsedNumber p = parse_number(s);
    if (p.ok()) return py::float_(p.value);
    if (s == "null" || s == "~") return py::none();
  }
  return py::str(s);
}

py::object python_of(const YAML::Node& n) {
  switch (n.Type()) {
    case YAML::NodeType::Map: {
      py::dict d;
      for (auto it = n.begin(); it != n.end(); ++it) d[py::str(it->first.Scalar())] = python_of(it->second);
      return d;
    }
    case YAML::NodeType::Sequence: {
      py::list l;
      for (const auto& e : n) l.append(python_of(e));
      return l;
    }
    case YAML::NodeType::Scalar:
      return scalar_of(n);
    default:
      return py::none();
  }
}

// A dict's scenario: its text is one flow line written by the Python layer, so the YAML
// positions mean nothing to the user; the messages name the key path.
Scenario from_text(const std::string& text, const std::string& name, bool keep_positions) {
  if (keep_positions) return parse_scenario(text, name);
  Scenario s;
  try {
    s = parse_scenario(text, name);
  } catch (const InputError& e) {
    if (e.file != name) throw;
    throw InputError(name, 0, 0, e.message);
  }
  s.marks.at.clear();  // later errors (check against the world) name the file and the key
  return s;
}

}  // namespace

void bind_scenario(py::module_& m) {
  py::class_<Scenario>(m, "Scenario",
                       "A mission's scenario: the keys, defaults and validation of the YAML "
                       "scenario files (README, Scenario files). Build one with "
                       "Scenario.from_file(), Scenario.from_dict() or Scenario.default().")
      .def_static("from_file", &load_scenario, py::arg("path"),
                  "Reads and checks a scenario YAML file; InputError names FILE:LINE:COL.")
      .def_static("_from_text", &from_text, py::arg("text"), py::arg("name"),
                  py::arg("keep_positions") = true)
      .def_static("default", &default_scenario,
                  "The built-in thesis-dense preset with 35 robots (what `ripsnav run` runs "
                  "without a scenario).")
      .def("to_yaml", &resolved_yaml,
           "The scenario as YAML with every default filled in (scenario.resolved.yaml without "
           "its version line); Scenario.from_dict(s.resolved()) gives an equal scenario.")
      .def("resolved",
           [](const Scenario& s) { return python_of(YAML::Load(resolved_yaml(s))); },
           "The scenario as a dict with every default filled in (the keys of to_yaml()).")
      .def_readonly("file", &Scenario::file, "The name errors use (the path, or '<dict>').")
      .def_readonly("dim", &Scenario::dim, "2 or 3.")
      .def_property_readonly("name", &scenario_name, "The file's stem (run folder names).")
      .def_property_readonly("mode", [](const Scenario& s) { return to_string(s.mode); },
                             "centralized | decentralized")
      .def_property_readonly("robots", [](const Scenario& s) { return s.robots.count; },
                             "robots.count (0 for a positions file).")
      .def_property_readonly("seed", [](const Scenario& s) { return s.robots.seed; }, "robots.seed")
      .def("__eq__",
           [](const Scenario& a, const Scenario& b) {
             Scenario c = a;
             c.file = b.file;  // the name errors use is no part of the value
             return c == b;
           })
      .def("__repr__", [](const Scenario& s) {
        return "<ripsnav.Scenario " + scenario_name(s) + ": " + std::to_string(s.dim) + "D, " +
               to_string(s.mode) + ">";
      });
}

}  // namespace ripsnav::py_bind
