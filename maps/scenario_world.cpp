#include <utility>

#include "maps/generators.hpp"
#include "maps/input_error.hpp"
#include "maps/mesh.hpp"
#include "maps/movingai.hpp"
#include "maps/octomap.hpp"
#include "maps/points_csv.hpp"
#include "maps/ros_map.hpp"
#include "maps/scenario.hpp"
#include "maps/scenario_parse.hpp"
#include "maps/world_json.hpp"

namespace ripsnav {
namespace {

using scenario_detail::fmt;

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

GeneratorDef generator_def(const MapSpec& m) {
  GeneratorDef def{m.builtin, m.seed, m.scale};
  def.door = static_cast<int>(m.door);
  def.room = static_cast<int>(m.room);
  def.corridor = static_cast<int>(m.corridor);
  def.hall = static_cast<int>(m.hall);
  return def;
}

ScenarioWorld load_world(const Scenario& s) {
  const MapSpec& m = s.map;
  switch (m.source) {
    case MapSource::Builtin: {
      const GeneratorDef def = generator_def(m);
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
