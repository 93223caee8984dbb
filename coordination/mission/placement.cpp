#include "coordination/mission/placement.hpp"

#include <cmath>
#include <numbers>
#include <unordered_map>

#include "geometry/point_grid.hpp"
#include "geometry/predicates.hpp"
#include "geometry/rng.hpp"
#include "topology/graph.hpp"
#include "topology/rips.hpp"

namespace ripsnav {
namespace {

// Incremental hashed grid of placed bodies (placement only, not a planning hot path).
template <int D>
class GrowingGrid {
 public:
  explicit GrowingGrid(double cell) : cell_(cell) {}
  void add(int id, const Vec<D>& p) { cells_[key(p)].push_back(id); }
  template <class F>
  void near(const Vec<D>& p, F&& f) const {
    Eigen::Matrix<std::int64_t, D, 1> c0 = cell(p), o = decltype(c0)::Constant(-1);
    while (true) {
      auto it = cells_.find(pack(c0 + o));
      if (it != cells_.end())
        for (int id : it->second) f(id);
      int d = 0;
      for (; d < D; ++d) {
        if (++o[d] <= 1) break;
        o[d] = -1;
      }
      if (d == D) break;
    }
  }

 private:
  Eigen::Matrix<std::int64_t, D, 1> cell(const Vec<D>& p) const {
    Eigen::Matrix<std::int64_t, D, 1> c;
    for (int d = 0; d < D; ++d) c[d] = static_cast<std::int64_t>(std::floor(p[d] / cell_));
    return c;
  }
  static std::uint64_t pack(const Eigen::Matrix<std::int64_t, D, 1>& c) {
    std::uint64_t k = 0;
    for (int d = 0; d < D; ++d) k = k * 0x100000001B3ull ^ static_cast<std::uint64_t>(c[d]);
    return k;
  }
  std::uint64_t key(const Vec<D>& p) const { return pack(cell(p)); }
  double cell_;
  std::unordered_map<std::uint64_t, std::vector<int>> cells_;
};

template <int D>
Vec<D> draw_in_ball(Rng& rng, const Vec<D>& c, double rho) {
  while (true) {
    Vec<D> u;
    for (int d = 0; d < D; ++d) u[d] = rng.uniform(-1.0, 1.0);
    if (u.squaredNorm() <= 1.0) return c + rho * u;
  }
}

template <int D>
bool try_place(const PlacementDef& def, const Vec<D>& start, double R, const RobotDef& robot,
               Environment<D>& env, std::uint64_t seed, std::vector<Vec<D>>& out) {
  Rng rng(seed);
  const double n = def.count;
  double rho = D == 2 ? R * std::sqrt(n / def.density) : R * std::cbrt(n / def.density);
  rho = std::max(rho, 2 * robot.radius);
  out.clear();
  GrowingGrid<D> grid(R);
  const double r = robot.radius;
  int failures = 0;
  while (static_cast<int>(out.size()) < def.count) {
    const Vec<D> p = out.empty() ? start : draw_in_ball<D>(rng, start, rho);
    bool ok = env.body_fits(p);
    bool sees = out.empty();
    if (ok) {
      grid.near(p, [&](int j) {
        if (!ok) return;
        if (compare_distance<D>(p, out[j], 2 * r) != Sign::Positive) ok = false;
      });
    }
    if (ok && !sees) {
      grid.near(p, [&](int j) {
        if (sees || !within<D>(p, out[j], R) || !env.sight_clear(p, out[j])) return;
        bool blocked = false;
        grid.near(0.5 * (p + out[j]), [&](int k) {
          if (k != j && compare_point_segment_distance<D>(out[k], p, out[j], r) != Sign::Positive)
            blocked = true;
        });
        if (!blocked) sees = true;
      });
    }
    if (ok && sees) {
      grid.add(static_cast<int>(out.size()), p);
      out.push_back(p);
      failures = 0;
    } else if (++failures > 4000) {
      if (out.empty()) return false;  // start itself is blocked: widen by drawing around it
      rho *= 1.1;
      failures = 0;
      if (rho > 1e3 * R) return false;
    }
  }
  return team_connected<D>(out, R, env);
}

}  // namespace

template <int D>
bool team_connected(std::span<const Vec<D>> pos, double R, Environment<D>& env) {
  const auto cx = RipsComplex<D>::build(pos, R);
  const int n = static_cast<int>(pos.size());
  std::vector<int> label;
  if (connected_components(CsrGraph::from_edges(n, cx.edges()), label) > 1) return false;
  std::vector<std::uint8_t> los;
  env.sensing(pos, cx.edges(), los);
  std::vector<std::array<int, 2>> sens;
  for (std::size_t e = 0; e < los.size(); ++e)
    if (los[e]) sens.push_back(cx.edges()[e]);
  return connected_components(CsrGraph::from_edges(n, sens), label) <= 1;
}

template <int D>
std::vector<Vec<D>> place_robots(const PlacementDef& def, const Vec<D>& start, double R,
                                 const RobotDef& robot, Environment<D>& env) {
  if (def.count < 1) throw PlacementError("robots.count must be at least 1");
  if (!env.body_fits(start))
    throw PlacementError("robots.start: a body of radius r does not fit at the start point");
  std::vector<Vec<D>> out;
  for (int a = 0; a < def.max_attempts; ++a)
    if (try_place<D>(def, start, R, robot, env, Rng::mix(def.seed, static_cast<std::uint64_t>(a)), out))
      return out;
  throw PlacementError("could not place " + std::to_string(def.count) +
                       " connected, non-overlapping robots near the start in " +
                       std::to_string(def.max_attempts) + " attempts (try a lower density)");
}

template std::vector<Vec2> place_robots<2>(const PlacementDef&, const Vec2&, double,
                                           const RobotDef&, Environment<2>&);
template std::vector<Vec3> place_robots<3>(const PlacementDef&, const Vec3&, double,
                                           const RobotDef&, Environment<3>&);
template bool team_connected<2>(std::span<const Vec2>, double, Environment<2>&);
template bool team_connected<3>(std::span<const Vec3>, double, Environment<3>&);

}  // namespace ripsnav
