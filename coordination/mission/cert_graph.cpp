#include "coordination/mission/cert_graph.hpp"

#include <algorithm>
#include <map>
#include <numeric>
#include <unordered_map>

#include "geometry/predicates.hpp"

namespace ripsnav::cert {

namespace {
// Below this many robots a thread team costs more than it saves.
constexpr int kParallelMin = 512;
}  // namespace

void UnionFind::reset(int n) {
  parent.resize(static_cast<std::size_t>(n));
  std::iota(parent.begin(), parent.end(), 0);
}
int UnionFind::find(int x) {
  while (parent[static_cast<std::size_t>(x)] != x) {
    auto& p = parent[static_cast<std::size_t>(x)];
    p = parent[static_cast<std::size_t>(p)];
    x = p;
  }
  return x;
}
void UnionFind::unite(int a, int b) {
  a = find(a);
  b = find(b);
  if (a != b) parent[static_cast<std::size_t>(std::max(a, b))] = std::min(a, b);
}

// The grid's cell is R/2: a box of side 2R covers about 6R^2 of cells. A box [p - R, p + R]
// (each bound rounded once, to nearest) holds every centre within R, and cells are monotone.
template <int D>
void comm_edges(std::span<const Vec<D>> pos, double R, const TeamFlags& team, PointGrid<D>& grid,
                std::vector<Edge>& out) {
  const int n = static_cast<int>(pos.size());
  grid.build(pos, R / 2);
  std::vector<std::vector<int>> nbr(static_cast<std::size_t>(n));
  const Vec<D> m = Vec<D>::Constant(R);
#pragma omp parallel for schedule(dynamic, 64) if (n > kParallelMin)
  for (int i = 0; i < n; ++i) {
    if (!is_active(team, i)) continue;
    const Vec<D>& p = pos[static_cast<std::size_t>(i)];
    auto& o = nbr[static_cast<std::size_t>(i)];
    grid.for_each_in_box(p - m, p + m, [&](int j) {
      if (j > i && is_active(team, j) && within<D>(p, pos[static_cast<std::size_t>(j)], R))
        o.push_back(j);
    });
    std::sort(o.begin(), o.end());
  }
  out.clear();
  for (int i = 0; i < n; ++i)
    for (const int j : nbr[static_cast<std::size_t>(i)]) out.push_back({i, j});
}

template <int D>
void mover_edges(std::span<const Vec<D>> pos, double R, const TeamFlags& team,
                 const PointGrid<D>& grid, int i, std::vector<Edge>& out) {
  if (!is_active(team, i)) return;
  const Vec<D>& p = pos[static_cast<std::size_t>(i)];
  const Vec<D> m = Vec<D>::Constant(R);
  grid.for_each_in_box(p - m, p + m, [&](int j) {
    if (j != i && is_active(team, j) && within<D>(p, pos[static_cast<std::size_t>(j)], R))
      out.push_back({std::min(i, j), std::max(i, j)});
  });
}

std::optional<Disconnection> find_disconnection(int n, std::span<const Edge> edges,
                                                std::span<const std::uint8_t> keep,
                                                const TeamFlags& team) {
  UnionFind uf;
  uf.reset(n);
  for (std::size_t k = 0; k < edges.size(); ++k) {
    const auto [i, j] = edges[k];
    if ((keep.empty() || keep[k]) && group_of(team, i) == group_of(team, j)) uf.unite(i, j);
  }
  std::map<int, int> first;  // group -> smallest active member
  std::optional<Disconnection> bad;
  for (int i = 0; i < n && !bad; ++i) {
    if (!is_active(team, i)) continue;
    const auto [it, fresh] = first.emplace(group_of(team, i), i);
    if (!fresh && uf.find(i) != uf.find(it->second))
      bad = Disconnection{it->second, i, group_of(team, i)};
  }
  if (!bad) return bad;
  std::vector<int> roots;
  for (int i = 0; i < n; ++i)
    if (is_active(team, i) && group_of(team, i) == bad->group) roots.push_back(uf.find(i));
  std::sort(roots.begin(), roots.end());
  bad->components = static_cast<int>(std::unique(roots.begin(), roots.end()) - roots.begin());
  return bad;
}

std::string disconnection_detail(const Disconnection& d, const char* graph, bool grouped) {
  std::string s = std::string(graph) + " graph: robots " + std::to_string(d.a) + " and " +
                  std::to_string(d.b) + " are not connected (" + std::to_string(d.components) +
                  " components";
  if (grouped) s += " in group " + std::to_string(d.group);
  return s + ")";
}

template <int D>
template <class F>
void LocalReach<D>::neighbours(int x, F&& f) const {
  const Vec<D>& p = pos_[static_cast<std::size_t>(x)];
  const Vec<D> m = Vec<D>::Constant(R_);
  const int g = group_of(*team_, x);
  grid_->for_each_in_box(p - m, p + m, [&](int y) {
    if (y == x || group_of(*team_, y) != g) return;
    const int a = std::min(x, y), b = std::max(x, y);
    const auto lo = edges_.begin() + first_[static_cast<std::size_t>(a)];
    const auto hi = edges_.begin() + first_[static_cast<std::size_t>(a) + 1];
    const auto it = std::lower_bound(lo, hi, Edge{a, b}, edge_less);
    if (it == hi || (*it)[1] != b) return;
    if (!keep_.empty() && !keep_[static_cast<std::size_t>(it - edges_.begin())]) return;
    f(y);
  });
}

template <int D>
bool LocalReach<D>::search(int u, int v, int& budget) {
  if (++gen_ >= (1u << 30)) {  // marks of old searches must not collide with new ones
    std::fill(mark_.begin(), mark_.end(), 0u);
    gen_ = 1;
  }
  const std::uint32_t base = 2 * gen_;
  for (auto& q : queue_) q.clear();
  mark_[static_cast<std::size_t>(u)] = base;
  mark_[static_cast<std::size_t>(v)] = base + 1;
  queue_[0].push_back(u);
  queue_[1].push_back(v);
  std::size_t head[2] = {0, 0};
  bool met = false;
  while (!met && head[0] < queue_[0].size() && head[1] < queue_[1].size()) {
    const int s = queue_[0].size() - head[0] <= queue_[1].size() - head[1] ? 0 : 1;
    const int x = queue_[s][head[s]++];
    neighbours(x, [&](int y) {
      if (met) return;
      std::uint32_t& my = mark_[static_cast<std::size_t>(y)];
      if (my == base + static_cast<std::uint32_t>(1 - s)) met = true;
      if (my >> 1 == gen_) return;
      my = base + static_cast<std::uint32_t>(s);
      queue_[s].push_back(y);
      --budget;
    });
    if (budget < 0) return false;
  }
  if (!met) return false;
  for (const auto& q : queue_)
    for (const int y : q) proven_.unite(u, y);
  return true;
}

template <int D>
bool LocalReach<D>::reconnected(std::span<const Vec<D>> pos, double R, const TeamFlags& team,
                                const PointGrid<D>& grid, std::span<const Edge> edges,
                                std::span<const int> first, std::span<const std::uint8_t> keep,
                                std::span<const Edge> removed, int budget) {
  if (removed.empty()) return true;
  pos_ = pos;
  R_ = R;
  team_ = &team;
  grid_ = &grid;
  edges_ = edges;
  first_ = first;
  keep_ = keep;
  const int n = static_cast<int>(pos.size());
  if (mark_.size() != pos.size()) {
    mark_.assign(pos.size(), 0u);
    gen_ = 0;
  }
  proven_.reset(n);
  for (const auto& [u, v] : removed) {
    if (proven_.find(u) == proven_.find(v)) continue;
    if (!search(u, v, budget)) return false;
  }
  return true;
}

template void comm_edges<2>(std::span<const Vec2>, double, const TeamFlags&, PointGrid<2>&,
                            std::vector<Edge>&);
template void comm_edges<3>(std::span<const Vec3>, double, const TeamFlags&, PointGrid<3>&,
                            std::vector<Edge>&);
template void mover_edges<2>(std::span<const Vec2>, double, const TeamFlags&,
                             const PointGrid<2>&, int, std::vector<Edge>&);
template void mover_edges<3>(std::span<const Vec3>, double, const TeamFlags&,
                             const PointGrid<3>&, int, std::vector<Edge>&);
template class LocalReach<2>;
template class LocalReach<3>;

}  // namespace ripsnav::cert

namespace ripsnav {

const char* to_string(ViolationKind k) {
  switch (k) {
    case ViolationKind::CommDisconnected:
      return "CommDisconnected";
    case ViolationKind::SensingDisconnected:
      return "SensingDisconnected";
    case ViolationKind::Collision:
      return "Collision";
    case ViolationKind::ObstacleClearance:
      return "ObstacleClearance";
    case ViolationKind::OutOfBounds:
      return "OutOfBounds";
    case ViolationKind::SweptObstacle:
      return "SweptObstacle";
    case ViolationKind::SweptCollision:
      return "SweptCollision";
    case ViolationKind::MoveMismatch:
      return "MoveMismatch";
    case ViolationKind::BadTiming:
      return "BadTiming";
    case ViolationKind::SpeedExceeded:
      return "SpeedExceeded";
  }
  return "Unknown";
}

template <int D>
std::vector<int> communication_components(std::span<const Vec<D>> pos, double R,
                                          std::span<const std::uint8_t> active) {
  const int n = static_cast<int>(pos.size());
  const TeamFlags team{active, {}};
  cert::UnionFind uf;
  uf.reset(n);
  PointGrid<D> grid;
  std::vector<Edge> edges;
  cert::comm_edges<D>(pos, R, team, grid, edges);
  for (const auto& [i, j] : edges) uf.unite(i, j);
  std::vector<int> label(static_cast<std::size_t>(n), -1);
  std::unordered_map<int, int> root_label;
  for (int i = 0; i < n; ++i) {
    if (!cert::is_active(team, i)) continue;
    const auto [it, fresh] = root_label.emplace(uf.find(i), static_cast<int>(root_label.size()));
    label[static_cast<std::size_t>(i)] = it->second;
  }
  return label;
}

template std::vector<int> communication_components<2>(std::span<const Vec2>, double,
                                                      std::span<const std::uint8_t>);
template std::vector<int> communication_components<3>(std::span<const Vec3>, double,
                                                      std::span<const std::uint8_t>);

}  // namespace ripsnav
