#include "coordination/mission/heuristic.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <array>
#include <mutex>
#include <queue>
#include <unordered_map>

#include "geometry/assert.hpp"

namespace ripsnav {
namespace {

constexpr double kUnreachable = 1e9;

template <int D>
class Euclidean final : public GoalHeuristic<D> {
 public:
  explicit Euclidean(const Vec<D>& g) : goal_(g) {}
  double value(const Vec<D>& p) const override { return (p - goal_).norm(); }
  Vec<D> descent(const Vec<D>& p) const override {
    const Vec<D> d = goal_ - p;
    const double n = d.norm();
    return n > 0 ? Vec<D>(d / n) : Vec<D>::Zero();
  }
  const Vec<D>& goal() const override { return goal_; }

 private:
  Vec<D> goal_;
};

template <int D>
class Geodesic final : public GoalHeuristic<D> {
 public:
  Geodesic(const Environment<D>& env, const Vec<D>& goal, const GeodesicDef& def, double r)
      : goal_(goal), min_(env.bounds_min()) {
    const Vec<D> ext = env.bounds_max() - min_;
    h_ = def.spacing > 0 ? def.spacing : r / 4;
    // Grow the spacing until the grid fits the node cap.
    while (true) {
      std::size_t n = 1;
      for (int d = 0; d < D; ++d) {
        dims_[d] = static_cast<std::int64_t>(std::floor(ext[d] / h_)) + 1;
        n *= static_cast<std::size_t>(dims_[d]);
      }
      if (n <= def.max_nodes) break;
      h_ *= 1.25;
    }
    const std::size_t n = total();
    free_.assign(n, 0);
#pragma omp parallel for schedule(static)
    for (std::int64_t i = 0; i < static_cast<std::int64_t>(n); ++i)
      free_[static_cast<std::size_t>(i)] = env.body_fits(node_pos(static_cast<std::size_t>(i)));
    field_.assign(n, std::numeric_limits<double>::infinity());
    dijkstra();
  }

  double value(const Vec<D>& p) const override {
    double best = std::numeric_limits<double>::infinity();
    Cell c0;
    for (int d = 0; d < D; ++d) c0[d] = static_cast<std::int64_t>(std::floor((p[d] - min_[d]) / h_)) - 1;
    // The node's position from its cell, not node_pos(i): the same doubles without the divisions.
    visit_block_cells(c0, 4, [&](std::size_t i, const Cell& c) {
      // field + distance >= field: a node no nearer than the best cannot lower it (exactly).
      if (!(field_[i] < best)) return;
      Vec<D> q;
      for (int d = 0; d < D; ++d) q[d] = min_[d] + static_cast<double>(c[d]) * h_;
      best = std::min(best, field_[i] + (p - q).norm());
    });
    return std::isfinite(best) ? best : kUnreachable + (p - goal_).norm();
  }

  Vec<D> descent(const Vec<D>& p) const override {
    Vec<D> g;
    for (int d = 0; d < D; ++d) {
      Vec<D> e = Vec<D>::Zero();
      e[d] = h_;
      g[d] = value(p - e) - value(p + e);
    }
    const double n = g.norm();
    if (n > 0 && std::isfinite(n)) return g / n;
    const Vec<D> d = goal_ - p;
    return d.norm() > 0 ? Vec<D>(d / d.norm()) : Vec<D>::Zero();
  }
  const Vec<D>& goal() const override { return goal_; }
  std::size_t memory_bytes() const override { return total() * (sizeof(double) + 1); }
  std::vector<Vec<D>> descent_path(const Vec<D>& p, double length, double step) const override;
  std::optional<double> value_holding(std::int64_t n, double spacing) const override {
    std::vector<std::size_t> order;
    for (std::size_t i = 0; i < field_.size(); ++i)
      if (std::isfinite(field_[i])) order.push_back(i);
    if (order.empty() || n < 1) return std::nullopt;
    std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
      return field_[a] != field_[b] ? field_[a] < field_[b] : a < b;
    });
    // Kept centres hashed by their cell of side `spacing`: a new one checks the 3^D around it.
    std::unordered_map<std::int64_t, std::vector<Vec<D>>> kept;
    const auto cell_of = [&](const Vec<D>& q, int d) {
      return static_cast<std::int64_t>(std::floor((q[d] - min_[d]) / spacing));
    };
    const auto key = [](const std::array<std::int64_t, 3>& c) {
      return (c[0] * 1'000'003 + c[1]) * 1'000'003 + c[2];
    };
    std::int64_t count = 0;
    double last = 0;
    for (const std::size_t i : order) {
      const Vec<D> q = node_pos(i);
      std::array<std::int64_t, 3> c{0, 0, 0};
      for (int d = 0; d < D; ++d) c[static_cast<std::size_t>(d)] = cell_of(q, d);
      bool near = false;
      std::array<std::int64_t, 3> o{-1, -1, D == 3 ? -1 : 0};
      while (!near) {
        std::array<std::int64_t, 3> m = c;
        for (std::size_t d = 0; d < 3; ++d) m[d] += o[d];
        if (const auto it = kept.find(key(m)); it != kept.end())
          for (const Vec<D>& k : it->second) near = near || (k - q).squaredNorm() < spacing * spacing;
        std::size_t d = 0;
        for (; d < static_cast<std::size_t>(D); ++d) {
          if (++o[d] <= 1) break;
          o[d] = -1;
        }
        if (d == static_cast<std::size_t>(D)) break;
      }
      if (near) continue;
      kept[key(c)].push_back(q);
      last = field_[i];
      if (++count == n) break;
    }
    return last;
  }

 private:
  using Cell = Eigen::Matrix<std::int64_t, D, 1>;

  std::size_t total() const {
    std::size_t n = 1;
    for (int d = 0; d < D; ++d) n *= static_cast<std::size_t>(dims_[d]);
    return n;
  }
  Vec<D> node_pos(std::size_t i) const {
    Vec<D> p;
    for (int d = 0; d < D; ++d) {
      p[d] = min_[d] + static_cast<double>(static_cast<std::int64_t>(i) % dims_[d]) * h_;
      i /= static_cast<std::size_t>(dims_[d]);
    }
    return p;
  }
  // Calls f(index) for the in-range nodes of the w^D block starting at cell c0.
  template <class F>
  void visit_block(const Cell& c0, int w, F&& f) const {
    visit_block_cells(c0, w, [&](std::size_t i, const Cell&) { f(i); });
  }
  // The same, with each node's cell: f(index, cell).
  template <class F>
  void visit_block_cells(const Cell& c0, int w, F&& f) const {
    Cell o = Cell::Zero();
    while (true) {
      bool in = true;
      std::size_t idx = 0, mul = 1;
      for (int d = 0; d < D; ++d) {
        const std::int64_t c = c0[d] + o[d];
        if (c < 0 || c >= dims_[d]) {
          in = false;
          break;
        }
        idx += static_cast<std::size_t>(c) * mul;
        mul *= static_cast<std::size_t>(dims_[d]);
      }
      if (in) f(idx, Cell(c0 + o));
      int d = 0;
      for (; d < D; ++d) {
        if (++o[d] < w) break;
        o[d] = 0;
      }
      if (d == D) break;
    }
  }

  void dijkstra() {
    using Item = std::pair<double, std::size_t>;
    std::priority_queue<Item, std::vector<Item>, std::greater<>> pq;
    Cell c0;
    for (int d = 0; d < D; ++d) c0[d] = static_cast<std::int64_t>(std::floor((goal_[d] - min_[d]) / h_));
    // Seed the free nodes around the goal with their straight distance.
    visit_block(c0, 2, [&](std::size_t i) {
      if (!free_[i]) return;
      const double v = (goal_ - node_pos(i)).norm();
      if (v < field_[i]) {
        field_[i] = v;
        pq.push({v, i});
      }
    });
    const std::vector<Cell> offs = neighbour_offsets();
    while (!pq.empty()) {
      const auto [dist, i] = pq.top();
      pq.pop();
      if (dist > field_[i]) continue;
      Cell c;
      std::size_t rem = i;
      for (int d = 0; d < D; ++d) {
        c[d] = static_cast<std::int64_t>(rem % static_cast<std::size_t>(dims_[d]));
        rem /= static_cast<std::size_t>(dims_[d]);
      }
      for (const Cell& off : offs) {
        const Cell n = c + off;
        bool in = true;
        std::size_t idx = 0, mul = 1;
        for (int d = 0; d < D; ++d) {
          if (n[d] < 0 || n[d] >= dims_[d]) {
            in = false;
            break;
          }
          idx += static_cast<std::size_t>(n[d]) * mul;
          mul *= static_cast<std::size_t>(dims_[d]);
        }
        if (!in || !free_[idx] || !corner_free(c, off)) continue;
        const double nd = dist + h_ * off.template cast<double>().norm();
        if (nd < field_[idx]) {
          field_[idx] = nd;
          pq.push({nd, idx});
        }
      }
    }
  }
  // The free, in-range neighbour of node i (cell c) one Dijkstra step nearer the goal: least
  // field + step cost (its parent), ties by index; npos at the goal or an unreachable node.
  std::size_t steepest(std::size_t i, const Cell& c, const std::vector<Cell>& offs) const {
    std::size_t best = static_cast<std::size_t>(-1);
    double bv = std::numeric_limits<double>::infinity();
    for (const Cell& off : offs) {
      const Cell n = c + off;
      std::size_t idx = 0, mul = 1;
      bool in = true;
      for (int d = 0; d < D && in; ++d) {
        in = n[d] >= 0 && n[d] < dims_[d];
        idx += static_cast<std::size_t>(n[d]) * mul;
        mul *= static_cast<std::size_t>(dims_[d]);
      }
      if (!in || !free_[idx] || !(field_[idx] < field_[i]) || !corner_free(c, off)) continue;
      const double v = field_[idx] + h_ * off.template cast<double>().norm();
      if (v < bv || (v == bv && idx < best)) {
        bv = v;
        best = idx;
      }
    }
    return best;
  }

  // The 3^D - 1 offsets to a node's face, edge and corner neighbours, in odometer order (the
  // order the field's Dijkstra and the descent walk break ties in).
  static std::vector<Cell> neighbour_offsets() {
    std::vector<Cell> offs;
    Cell o = Cell::Constant(-1);
    while (true) {
      if (!o.isZero()) offs.push_back(o);
      int d = 0;
      for (; d < D; ++d) {
        if (++o[d] <= 1) break;
        o[d] = -1;
      }
      if (d == D) break;
    }
    return offs;
  }
  // Multi-source BFS over face neighbours from the blocked nodes (and the grid's border).
  void build_depth() const {
    const std::size_t n = total();
    depth_.assign(n, std::numeric_limits<std::uint16_t>::max());
    std::vector<std::size_t> q;
    const auto cell_of = [&](std::size_t i) {
      Cell c;
      for (int d = 0; d < D; ++d) {
        c[d] = static_cast<std::int64_t>(i % static_cast<std::size_t>(dims_[d]));
        i /= static_cast<std::size_t>(dims_[d]);
      }
      return c;
    };
    for (std::size_t i = 0; i < n; ++i) {
      const Cell c = cell_of(i);
      bool border = false;
      for (int d = 0; d < D; ++d) border = border || c[d] == 0 || c[d] == dims_[d] - 1;
      if (!free_[i] || border) {
        depth_[i] = free_[i] ? 1 : 0;
        q.push_back(i);
      }
    }
    for (std::size_t h = 0; h < q.size(); ++h) {
      const std::size_t i = q[h];
      const Cell c = cell_of(i);
      std::size_t mul = 1;
      for (int d = 0; d < D; ++d) {
        for (const int s : {-1, 1}) {
          const std::int64_t x = c[d] + s;
          if (x < 0 || x >= dims_[d]) continue;
          const std::size_t j = s < 0 ? i - mul : i + mul;
          if (depth_[j] != std::numeric_limits<std::uint16_t>::max()) continue;
          depth_[j] = static_cast<std::uint16_t>(std::min<int>(depth_[i] + 1, 65534));
          q.push_back(j);
        }
        mul *= static_cast<std::size_t>(dims_[d]);
      }
    }
  }
  // From free node i (cell c), up to `steps` moves to the free neighbour (no corner cutting) of
  // greatest depth_ above the current one, ties by index: the point nearest the middle of a
  // corridor or a door, where a sight line keeps the most room on both sides.
  std::pair<std::size_t, Cell> centre(std::size_t i, Cell c, int steps, const std::vector<Cell>& offs) const {
    for (int k = 0; k < steps; ++k) {
      std::size_t best = i;
      Cell bc = c;
      for (const Cell& off : offs) {
        const Cell n = c + off;
        std::size_t idx = 0, mul = 1;
        bool in = true;
        for (int d = 0; d < D && in; ++d) {
          in = n[d] >= 0 && n[d] < dims_[d];
          idx += static_cast<std::size_t>(n[d]) * mul;
          mul *= static_cast<std::size_t>(dims_[d]);
        }
        if (!in || !free_[idx] || !std::isfinite(field_[idx]) || !corner_free(c, off)) continue;
        if (depth_[idx] > depth_[best] || (depth_[idx] == depth_[best] && best != i && idx < best)) {
          best = idx;
          bc = n;
        }
      }
      if (best == i) break;
      i = best;
      c = bc;
    }
    return {i, c};
  }

  // A diagonal step needs every axis-aligned intermediate node free (no corner cutting).
  bool corner_free(const Cell& c, const Cell& off) const {
    for (int d = 0; d < D; ++d) {
      if (off[d] == 0) continue;
      Cell m = c;
      m[d] += off[d];
      std::size_t idx = 0, mul = 1;
      for (int e = 0; e < D; ++e) {
        idx += static_cast<std::size_t>(m[e]) * mul;
        mul *= static_cast<std::size_t>(dims_[e]);
      }
      if (!free_[idx]) return false;
    }
    return true;
  }

  Vec<D> goal_;
  Vec<D> min_;
  double h_ = 1.0;
  Cell dims_ = Cell::Ones();
  std::vector<std::uint8_t> free_;
  std::vector<double> field_;
  // Face-neighbour steps from each free node to the nearest blocked or out-of-range one, built on
  // the first descent_path call (passage candidates only need it).
  mutable std::once_flag depth_once_;
  mutable std::vector<std::uint16_t> depth_;
};

// The walk starts at the node that gives value(p) (ties: the first in block order) and follows
// steepest(); its nodes are exact grid positions, so every caller gets the same doubles.
template <int D>
std::vector<Vec<D>> Geodesic<D>::descent_path(const Vec<D>& p, double length, double step) const {
  std::vector<Vec<D>> out;
  const auto at_cell = [&](const Cell& c) {
    Vec<D> q;
    for (int d = 0; d < D; ++d) q[d] = min_[d] + static_cast<double>(c[d]) * h_;
    return q;
  };
  Cell c0;
  for (int d = 0; d < D; ++d) c0[d] = static_cast<std::int64_t>(std::floor((p[d] - min_[d]) / h_)) - 1;
  double best = std::numeric_limits<double>::infinity();
  std::size_t i = static_cast<std::size_t>(-1);
  Cell c = c0;
  visit_block_cells(c0, 4, [&](std::size_t j, const Cell& cj) {
    if (!std::isfinite(field_[j])) return;
    const double v = field_[j] + (p - at_cell(cj)).norm();
    if (v < best) {
      best = v;
      i = j;
      c = cj;
    }
  });
  if (i == static_cast<std::size_t>(-1)) return out;
  const std::vector<Cell> offs = neighbour_offsets();
  std::call_once(depth_once_, [this] { build_depth(); });
  // Each kept node is followed by its centred twin (within 2 step of it) when that differs: the
  // shortest path hugs inner corners at clearance r, where a sight line round the next turn
  // grazes the corner; the twin, nearer the corridor's middle, sees further round it.
  const int climb = std::max(1, static_cast<int>(std::ceil(2 * step / h_)));
  const auto emit = [&](const Vec<D>& x) {
    if ((x - p).norm() > length) return;
    for (const Vec<D>& y : out)
      if (y == x) return;
    out.push_back(x);
  };
  Vec<D> q = at_cell(c);
  double arc = (q - p).norm(), next = step;
  while (arc <= 1.5 * length) {
    if (arc >= next) {
      emit(q);
      const auto [ti, tc] = centre(i, c, climb, offs);
      if (ti != i) emit(at_cell(tc));
      while (next <= arc) next += step;
    }
    const std::size_t n = steepest(i, c, offs);
    if (n == static_cast<std::size_t>(-1)) break;
    Cell cn;
    std::size_t rem = n;
    for (int d = 0; d < D; ++d) {
      cn[d] = static_cast<std::int64_t>(rem % static_cast<std::size_t>(dims_[d]));
      rem /= static_cast<std::size_t>(dims_[d]);
    }
    const Vec<D> qn = at_cell(cn);
    arc += (qn - q).norm();
    i = n;
    c = cn;
    q = qn;
  }
  return out;
}

}  // namespace

template <int D>
std::unique_ptr<GoalHeuristic<D>> make_euclidean(const Vec<D>& goal) {
  return std::make_unique<Euclidean<D>>(goal);
}

template <int D>
std::unique_ptr<GoalHeuristic<D>> make_geodesic(const Environment<D>& env, const Vec<D>& goal,
                                            const GeodesicDef& def, double robot_radius) {
  return std::make_unique<Geodesic<D>>(env, goal, def, robot_radius);
}

template std::unique_ptr<GoalHeuristic<2>> make_euclidean<2>(const Vec2&);
template std::unique_ptr<GoalHeuristic<3>> make_euclidean<3>(const Vec3&);
template std::unique_ptr<GoalHeuristic<2>> make_geodesic<2>(const Environment<2>&, const Vec2&,
                                                        const GeodesicDef&, double);
template std::unique_ptr<GoalHeuristic<3>> make_geodesic<3>(const Environment<3>&, const Vec3&,
                                                        const GeodesicDef&, double);

}  // namespace ripsnav
