#include <cstdio>
#include <sstream>

#include "maps/scenario.hpp"
#include "maps/scenario_parse.hpp"

namespace ripsnav {
namespace {

using scenario_detail::fmt;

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
    if (m.builtin == "rooms") o << "  door: " << m.door << "\n  room: " << m.room << "\n";
    if (m.builtin == "maze") o << "  corridor: " << m.corridor << "\n  hall: " << m.hall << "\n";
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
    << "\n  radius: " << (s.goal.radius ? fmt(*s.goal.radius) : "auto")
    << "\n  region: " << (s.goal.region ? to_string(*s.goal.region) : "auto") << "\n";
  o << "heuristic: " << to_string(s.heuristic) << "\nmode: " << to_string(s.mode)
    << "\nmax_steps: " << s.max_steps << "\n";
  o << "planner:\n  tail: " << to_string(s.planner.tail) << "\n  eta: " << fmt(s.planner.eta)
    << "\n  max_candidates: " << s.planner.max_candidates
    << "\n  retry_candidates: " << s.planner.retry_candidates
    << "\n  passage: " << (s.planner.passage ? "true" : "false")
    << "\n  passage_relay: " << (s.planner.passage_relay ? "true" : "false")
    << "\n  pushes: " << (s.planner.pushes == 0 ? std::string("auto") : std::to_string(s.planner.pushes))
    << "\n  motion: " << to_string(s.planner.motion)
    << "\n  later_cap: " << (s.planner.later_cap_per_component ? "component" : "push") << "\n";
  if (s.events.empty()) {
    o << "events: []\n";
  } else {
    o << "events:\n";
    for (const auto& e : s.events) o << emit_event(e);
  }
  return o.str();
}

}  // namespace ripsnav
