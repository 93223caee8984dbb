#include "render/scene_builder.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <span>
#include <string>

#include "geometry/predicates.hpp"
#include "geometry/world.hpp"
#include "topology/fences.hpp"
#include "topology/neighbor_grid.hpp"
#include "topology/rips.hpp"

namespace ripsnav::render {
namespace {

P3 to_p3(const Vec3& v) { return {float(v[0]), float(v[1]), float(v[2])}; }

template <int D>
Vec<D> head(const Vec3& v) {
  return v.head<D>();
}

// --- sight lines against obstacles (exact) -----------------------------------------------------

bool between(double a, double b, double x) { return std::min(a, b) <= x && x <= std::max(a, b); }

// Closed segments pq and ab share a point.
bool segments_meet(const Vec2& p, const Vec2& q, const Vec2& a, const Vec2& b) {
  const Sign o1 = orientation(p, q, a), o2 = orientation(p, q, b);
  const Sign o3 = orientation(a, b, p), o4 = orientation(a, b, q);
  if (o1 != o2 && o3 != o4) return true;
  auto on = [](const Vec2& s, const Vec2& t, const Vec2& x) {
    return between(s[0], t[0], x[0]) && between(s[1], t[1], x[1]);
  };
  return (o1 == Sign::Zero && on(p, q, a)) || (o2 == Sign::Zero && on(p, q, b)) ||
         (o3 == Sign::Zero && on(a, b, p)) || (o4 == Sign::Zero && on(a, b, q));
}

bool sight_clear(const World2& w, const Vec2& p, const Vec2& q,
                 std::vector<std::uint32_t>& scratch) {
  Aabb2 box;
  box.min = p.cwiseMin(q);
  box.max = p.cwiseMax(q);
  w.segments_near(box, scratch);
  for (const std::uint32_t id : scratch) {
    const Segment2& s = w.segments()[id];
    if (segments_meet(p, q, s.a, s.b)) return false;
  }
  return true;
}

Vec2 drop_axis(const Vec3& v, int axis) {
  return axis == 0 ? Vec2(v[1], v[2]) : axis == 1 ? Vec2(v[0], v[2]) : Vec2(v[0], v[1]);
}

// Closed segment pq meets closed triangle t.
bool segment_meets_triangle(const Vec3& p, const Vec3& q, const Triangle3& t) {
  const Sign sp = orientation(t[0], t[1], t[2], p), sq = orientation(t[0], t[1], t[2], q);
  if (sp == sq && sp != Sign::Zero) return false;
  if (sp == Sign::Zero && sq == Sign::Zero) {
    // Coplanar: project along the normal's largest axis (a choice, not a decision; the projected
    // triangle is then non-degenerate) and test in 2D exactly.
    const Vec3 n = (t[1] - t[0]).cross(t[2] - t[0]);
    int axis = 0;
    for (int i = 1; i < 3; ++i)
      if (std::abs(n[i]) > std::abs(n[axis])) axis = i;
    const Vec2 a = drop_axis(t[0], axis), b = drop_axis(t[1], axis), c = drop_axis(t[2], axis);
    const Vec2 p2 = drop_axis(p, axis), q2 = drop_axis(q, axis);
    auto inside = [&](const Vec2& x) {
      const Sign s1 = orientation(a, b, x), s2 = orientation(b, c, x), s3 = orientation(c, a, x);
      const bool has_pos = s1 == Sign::Positive || s2 == Sign::Positive || s3 == Sign::Positive;
      const bool has_neg = s1 == Sign::Negative || s2 == Sign::Negative || s3 == Sign::Negative;
      return !(has_pos && has_neg);
    };
    return inside(p2) || segments_meet(p2, q2, a, b) || segments_meet(p2, q2, b, c) ||
           segments_meet(p2, q2, c, a);
  }
  // The segment reaches the plane; it meets the triangle iff the line through it passes inside or
  // on the boundary: the three edge orientations do not take both strict signs.
  const Sign s1 = orientation(p, q, t[0], t[1]), s2 = orientation(p, q, t[1], t[2]),
             s3 = orientation(p, q, t[2], t[0]);
  const bool has_pos = s1 == Sign::Positive || s2 == Sign::Positive || s3 == Sign::Positive;
  const bool has_neg = s1 == Sign::Negative || s2 == Sign::Negative || s3 == Sign::Negative;
  return !(has_pos && has_neg);
}

bool sight_clear(const World3& w, const Vec3& p, const Vec3& q,
                 std::vector<std::uint32_t>& scratch) {
  Aabb3 box;
  box.min = p.cwiseMin(q);
  box.max = p.cwiseMax(q);
  w.triangles_near(box, scratch);
  for (const std::uint32_t id : scratch) {
    if (segment_meets_triangle(p, q, w.triangles()[id])) return false;
  }
  return true;
}

// --- scene parts ---------------------------------------------------------------------------------

double nice_step(double x) {
  const double e = std::pow(10.0, std::floor(std::log10(x)));
  for (const double m : {1.0, 2.0, 5.0, 10.0}) {
    if (m * e >= x) return m * e;
  }
  return 10 * e;
}

void add_obstacles(Scene& s, const World2& w) {
  s.bounds_min = {float(w.bounds().min[0]), float(w.bounds().min[1]), 0};
  s.bounds_max = {float(w.bounds().max[0]), float(w.bounds().max[1]), 0};
  for (const Polygon& poly : w.obstacles()) {
    auto ring = [&](const std::vector<Vec2>& r) {
      std::vector<P2> out;
      out.reserve(r.size());
      for (const Vec2& v : r) out.push_back({float(v[0]), float(v[1])});
      s.obstacle_rings.push_back(std::move(out));
    };
    ring(poly.outer);
    for (const auto& h : poly.holes) ring(h);
  }
}

void add_obstacles(Scene& s, const World3& w) {
  s.bounds_min = to_p3(w.bounds().min);
  s.bounds_max = to_p3(w.bounds().max);
  for (const Triangle3& t : w.triangles()) {
    s.obstacle_triangles.push_back({{to_p3(t[0]), to_p3(t[1]), to_p3(t[2])}, s.obstacle_fill});
  }
}

void add_grid(Scene& s, const Color& c) {
  const float z = s.bounds_min[2];
  const double ext = std::max(s.bounds_max[0] - s.bounds_min[0], s.bounds_max[1] - s.bounds_min[1]);
  if (!(ext > 0)) return;
  const double step = nice_step(ext / 12);
  for (int axis = 0; axis < 2; ++axis) {
    const int other = 1 - axis;
    for (double v = std::ceil(s.bounds_min[axis] / step) * step; v <= s.bounds_max[axis];
         v += step) {
      P3 a{}, b{};
      a[axis] = b[axis] = float(v);
      a[other] = s.bounds_min[other];
      b[other] = s.bounds_max[other];
      a[2] = b[2] = z;
      s.lines.push_back({a, b, c, 1.0f});
    }
  }
}

std::string overlay_line1(const RunData& run, const RobotFrame& fr, const FrameTime& at) {
  const int failed = int(std::count(fr.failed.begin(), fr.failed.end(), true));
  std::string s = "step " + std::to_string(fr.step);
  if (run.summary.steps) s += "/" + std::to_string(*run.summary.steps);
  if (at.clock_s) {
    char buf[48];
    std::snprintf(buf, sizeof buf, "   t %.2f s", *at.clock_s);
    s += buf;
  }
  s += "   robots " + std::to_string(fr.pos.size());
  if (failed > 0) s += " (" + std::to_string(failed) + " failed)";
  if (!run.summary.status.empty()) s += "   status " + run.summary.status;
  if (!run.summary.mode.empty()) s += "   " + run.summary.mode;
  return s;
}

// One push: "next: frontier K, path of L, M moves"; several: "next: 3 pushes, frontier
// K0/K1/K2, paths of L0/L1/L2, M moves".
std::string overlay_line2(const PlanRow* plan, std::size_t moves) {
  if (!plan) return "final configuration";
  const auto kind = [](const PushRow& p) {
    return p.frontier_kind.empty() ? std::string("-") : p.frontier_kind;
  };
  std::string s = "next: ";
  if (plan->num_pushes() == 1) {
    s += "frontier " + kind(*plan) + ", path of " + std::to_string(plan->path.size());
  } else {
    std::string kinds, lengths;
    for (int j = 0; j < plan->num_pushes(); ++j) {
      kinds += (j ? "/" : "") + kind(plan->push(j));
      lengths += (j ? "/" : "") + std::to_string(plan->push(j).path.size());
    }
    s +=
        std::to_string(plan->num_pushes()) + " pushes, frontier " + kinds + ", paths of " + lengths;
  }
  return s + ", " + std::to_string(moves) + " moves";
}

template <int D>
void add_team(Scene& s, const RunData& run, const RobotFrame& fr, const SceneDef& def,
              const std::vector<RobotRole>& roles) {
  const Palette& pal = def.palette;
  const double R = run.summary.R, r = run.summary.r;
  std::vector<int> active;
  std::vector<Vec<D>> pts;
  for (std::size_t i = 0; i < fr.pos.size(); ++i) {
    if (!fr.failed[i]) {
      active.push_back(int(i));
      pts.push_back(head<D>(fr.pos[i]));
    }
  }
  // Team box: the active robots, or everybody when all failed.
  Vec3 lo = Vec3::Constant(INFINITY), hi = Vec3::Constant(-INFINITY);
  for (std::size_t i = 0; i < fr.pos.size(); ++i) {
    if (active.empty() || !fr.failed[i]) {
      lo = lo.cwiseMin(fr.pos[i]);
      hi = hi.cwiseMax(fr.pos[i]);
    }
  }
  s.team_min = to_p3(lo);
  s.team_max = to_p3(hi);
  s.team_margin = float(R);

  const bool need_cx = def.edges || def.simplices || def.fences || def.tetrahedra;
  if (need_cx && !pts.empty()) {
    const RipsComplex<D> cx = RipsComplex<D>::build(std::span<const Vec<D>>(pts), R);
    auto world_p = [&](int local) {
      return to_p3(fr.pos[std::size_t(active[std::size_t(local)])]);
    };

    if constexpr (D == 2) {
      if (def.simplices) {
        for (const auto& t : cx.triangles()) {
          s.triangles.push_back({{world_p(t[0]), world_p(t[1]), world_p(t[2])}, pal.simplex});
        }
      }
    } else {
      if (def.tetrahedra) {
        for (const auto& t : cx.tetrahedra()) {
          const int faces[4][3] = {{0, 1, 2}, {0, 1, 3}, {0, 2, 3}, {1, 2, 3}};
          for (const auto& f : faces) {
            s.triangles.push_back({{world_p(t[std::size_t(f[0])]), world_p(t[std::size_t(f[1])]),
                                    world_p(t[std::size_t(f[2])])},
                                   pal.simplex});
          }
        }
      }
    }

    if (def.edges) {
      // Sensing: obstacles via the world, bodies via a grid of every robot centre. A segment of
      // length <= R has all points within R/2 of its midpoint, so bodies within r of it lie
      // within R/2 + r of the midpoint.
      std::vector<Vec<D>> all;
      for (const Vec3& p : fr.pos) all.push_back(head<D>(p));
      const NeighborGrid<D> grid(std::span<const Vec<D>>(all), R / 2 + r);
      std::vector<std::uint32_t> scratch;
      std::vector<Line> blocked, seen;
      for (const auto& e : cx.edges()) {
        const int a = active[std::size_t(e[0])], b = active[std::size_t(e[1])];
        const Vec<D>& p = all[std::size_t(a)];
        const Vec<D>& q = all[std::size_t(b)];
        bool clear = true;
        if (def.sensing) {
          if constexpr (D == 2) {
            clear = sight_clear(std::get<World2>(*run.world), p, q, scratch);
          } else {
            clear = sight_clear(std::get<World3>(*run.world), p, q, scratch);
          }
          if (clear) {
            const Vec<D> mid = 0.5 * (p + q);
            grid.for_each_candidate(mid, [&](int k) {
              if (clear && k != a && k != b &&
                  compare_point_segment_distance<D>(all[std::size_t(k)], p, q, r) !=
                      Sign::Positive) {
                clear = false;
              }
            });
          }
        }
        Line l{to_p3(fr.pos[std::size_t(a)]), to_p3(fr.pos[std::size_t(b)]),
               clear ? pal.sensing_edge : pal.comm_edge, clear ? def.sensing_px : def.edge_px};
        (clear ? seen : blocked).push_back(l);
      }
      s.lines.insert(s.lines.end(), blocked.begin(), blocked.end());
      s.lines.insert(s.lines.end(), seen.begin(), seen.end());
    }

    if (def.fences) {
      const auto fences = find_fences<D>(cx, std::span<const Vec<D>>(pts), R, run.summary.delta);
      for (const Fence<D>& f : fences) {
        if constexpr (D == 2) {
          s.lines.push_back(
              {world_p(f.simplex[0]), world_p(f.simplex[1]), pal.fence, def.fence_px});
        } else {
          // Faces only: outlining every boundary triangle would hide the team.
          s.triangles.push_back(
              {{world_p(f.simplex[0]), world_p(f.simplex[1]), world_p(f.simplex[2])},
               pal.fence_face});
        }
      }
    }
  }

  for (std::size_t i = 0; i < fr.pos.size(); ++i) {
    const RobotRole role = roles[i];
    s.balls.push_back({to_p3(fr.pos[i]), float(r), pal.robot[std::size_t(role)], pal.robot_outline,
                       role == RobotRole::Failed});
  }
}

// Fence of the plan (its ids), highlighted over the other fences.
void add_frontier_fence(Scene& s, const RobotFrame& fr, const PushRow& plan, const SceneDef& def) {
  const Palette& pal = def.palette;
  const auto& ids = plan.fence;
  // A plan may name robots inserted at its step, which the frame before it does not show.
  for (const int id : ids)
    if (std::size_t(id) >= fr.pos.size()) return;
  if (ids.size() == 2) {
    s.lines.push_back({to_p3(fr.pos[std::size_t(ids[0])]), to_p3(fr.pos[std::size_t(ids[1])]),
                       pal.frontier_fence, def.fence_px + 1.0f});
  } else if (ids.size() == 3) {
    const P3 a = to_p3(fr.pos[std::size_t(ids[0])]), b = to_p3(fr.pos[std::size_t(ids[1])]),
             c = to_p3(fr.pos[std::size_t(ids[2])]);
    Color face = pal.frontier_fence;
    face.a = 110;
    s.triangles.push_back({{a, b, c}, face});
    for (const auto& [u, v] : {std::pair{a, b}, std::pair{b, c}, std::pair{c, a}}) {
      s.lines.push_back({u, v, pal.frontier_fence, def.fence_px});
    }
  }
}

}  // namespace

const char* to_string(RobotRole r) {
  switch (r) {
    case RobotRole::Idle:
      return "idle";
    case RobotRole::OnPath:
      return "on path";
    case RobotRole::Head:
      return "head";
    case RobotRole::Tail:
      return "tail";
    case RobotRole::Failed:
      return "failed";
  }
  return "?";
}

std::vector<RobotRole> robot_roles(const RunData& run, std::size_t frame) {
  const RobotFrame& fr = run.frames.at(frame);
  std::vector<RobotRole> roles(fr.pos.size(), RobotRole::Idle);
  // Across pushes the strongest role wins: tail over head over on path (within one push the tail
  // also wins when the path is a single robot).
  const auto rank = [](RobotRole r) {
    return r == RobotRole::Tail ? 3 : r == RobotRole::Head ? 2 : r == RobotRole::OnPath ? 1 : 0;
  };
  const auto set = [&](int id, RobotRole r) {
    if (std::size_t(id) >= roles.size()) return;  // not yet inserted
    RobotRole& cur = roles[std::size_t(id)];
    if (rank(r) > rank(cur)) cur = r;
  };
  const auto it = run.plans.find(fr.step + 1);
  for (int j = 0; it != run.plans.end() && j < it->second.num_pushes(); ++j) {
    const auto& path = it->second.push(j).path;
    if (path.empty()) continue;
    for (const int id : path) set(id, RobotRole::OnPath);
    set(path.back(), RobotRole::Head);
    set(path.front(), RobotRole::Tail);
  }
  for (std::size_t i = 0; i < fr.pos.size(); ++i) {
    if (fr.failed[i]) roles[i] = RobotRole::Failed;
  }
  return roles;
}

Scene build_scene(const RunData& run, std::size_t frame, const SceneDef& def) {
  FrameTime at;
  at.frame = frame;
  return build_scene(run, at, def);
}

Scene build_scene(const RunData& run, const FrameTime& at, const SceneDef& def) {
  // Sampled frames show the team in mid-motion; the plan and roles stay those of the step.
  RobotFrame moved;
  const RobotFrame* shown = &run.frames.at(at.frame);
  if (at.local_s) {
    moved = positions_at(run, at);
    shown = &moved;
  }
  const RobotFrame& fr = *shown;
  const Palette& pal = def.palette;
  Scene s;
  s.dim = run.dim;
  s.background = pal.background;
  s.obstacle_fill = pal.obstacle;
  s.obstacle_edge = pal.obstacle_edge;
  s.text = pal.text;
  s.text_box = pal.text_box;
  if (run.dim == 2) {
    add_obstacles(s, std::get<World2>(*run.world));
  } else {
    s.obstacle_fill = pal.obstacle_mesh;
    add_obstacles(s, std::get<World3>(*run.world));
  }
  if (def.grid) add_grid(s, pal.grid);

  if (def.goal) {
    const P3 g = to_p3(run.summary.goal);
    if (run.summary.goal_radius > 0) {
      s.regions.push_back({g, float(run.summary.goal_radius), pal.goal_fill, pal.goal_edge});
    } else {
      s.markers.push_back({g, MarkerShape::Ring, 8.0f, pal.goal_edge, pal.goal_edge});
    }
  }

  const auto plan_it = run.plans.find(fr.step + 1);
  const PlanRow* plan = plan_it != run.plans.end() ? &plan_it->second : nullptr;
  const auto moves_it = run.moves.find(fr.step + 1);
  const std::size_t n_moves = moves_it != run.moves.end() ? moves_it->second.size() : 0;

  std::vector<RobotRole> roles = robot_roles(run, at.frame);
  if (!def.path) {
    for (RobotRole& role : roles) {
      if (role != RobotRole::Failed) role = RobotRole::Idle;
    }
  }
  if (run.dim == 2) {
    add_team<2>(s, run, fr, def, roles);
  } else {
    add_team<3>(s, run, fr, def, roles);
  }

  if (def.path && plan) {
    if (def.fences) {
      for (int j = 0; j < plan->num_pushes(); ++j) add_frontier_fence(s, fr, plan->push(j), def);
    }
    if (moves_it != run.moves.end()) {
      for (const MoveRow& m : moves_it->second) {
        s.arrows.push_back({to_p3(m.from), to_p3(m.to), pal.arrow, 2.0f, 9.0f});
      }
    }
    for (int j = 0; j < plan->num_pushes(); ++j) {
      const PushRow& p = plan->push(j);
      if (p.frontier) {
        s.markers.push_back(
            {to_p3(*p.frontier), MarkerShape::Diamond, 8.0f, pal.frontier, pal.frontier_outline});
      }
    }
  }

  if (def.text) {
    s.overlay.push_back(overlay_line1(run, fr, at));
    s.overlay.push_back(overlay_line2(plan, n_moves));
  }
  return s;
}

}  // namespace ripsnav::render
