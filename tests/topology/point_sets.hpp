// Seeded point sets and brute-force oracles shared by the topology tests.
#pragma once
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "geometry/predicates.hpp"
#include "geometry/types.hpp"

namespace ripsnav::testing {

// Random points mixed with the cases that break naive code: coincident points, collinear runs
// (and a coplanar slab in 3D), and lattice points spaced exactly R (R is a power of two, so the
// lattice distances are exact). Ids are shuffled.
template <int D>
std::vector<Vec<D>> mixed_points(std::uint64_t seed, int n_random, double box, double R) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, box);
  std::vector<Vec<D>> pts;
  for (int i = 0; i < n_random; ++i) {
    Vec<D> p;
    for (int a = 0; a < D; ++a) p[a] = u(rng);
    pts.push_back(p);
  }
  // Coincident points.
  for (int i = 0; i < n_random / 10; ++i) pts.push_back(pts[rng() % pts.size()]);
  // Axis-aligned collinear run with spacing R/2 and a diagonal run.
  Vec<D> base;
  for (int a = 0; a < D; ++a) base[a] = std::floor(u(rng) / R) * R;
  for (int t = 0; t < 6; ++t) {
    Vec<D> p = base;
    p[0] += t * 0.5 * R;
    pts.push_back(p);
    Vec<D> q = base;
    q[0] += t * 0.6 * R;
    q[1] += t * 0.8 * R;
    pts.push_back(q);
  }
  // Lattice block spaced exactly R.
  Vec<D> corner;
  for (int a = 0; a < D; ++a) corner[a] = std::floor(u(rng) / R) * R + 0.25 * R;
  const int side = D == 2 ? 4 : 3;
  const int cells = D == 2 ? side * side : side * side * side;
  for (int m = 0; m < cells; ++m) {
    Vec<D> p = corner;
    int r = m;
    for (int a = 0; a < D; ++a, r /= side) p[a] += (r % side) * R;
    pts.push_back(p);
  }
  if constexpr (D == 3) {
    // Coplanar slab: z fixed.
    const double z = std::floor(u(rng) / R) * R;
    for (int i = 0; i < 8; ++i) pts.push_back(Vec3(u(rng), u(rng), z));
  }
  std::shuffle(pts.begin(), pts.end(), rng);
  return pts;
}

// O(N^2) / O(N^3) / O(N^4) Rips simplices by direct enumeration (pruned by adjacency only).
template <int D>
struct BruteComplex {
  std::vector<std::array<int, 2>> edges;
  std::vector<std::array<int, 3>> triangles;
  std::vector<std::array<int, 4>> tetrahedra;
  std::vector<std::vector<int>> neighbors;
};

template <int D>
BruteComplex<D> brute_complex(const std::vector<Vec<D>>& pts, double R) {
  const int n = static_cast<int>(pts.size());
  std::vector<std::vector<char>> w(n, std::vector<char>(n, 0));
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) w[i][j] = i != j && within<D>(pts[i], pts[j], R);
  BruteComplex<D> b;
  b.neighbors.resize(n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      if (w[i][j]) b.neighbors[i].push_back(j);
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j) {
      if (!w[i][j]) continue;
      b.edges.push_back({i, j});
      for (int k = j + 1; k < n; ++k) {
        if (!w[i][k] || !w[j][k]) continue;
        b.triangles.push_back({i, j, k});
        if constexpr (D == 3) {
          for (int l = k + 1; l < n; ++l)
            if (w[i][l] && w[j][l] && w[k][l]) b.tetrahedra.push_back({i, j, k, l});
        }
      }
    }
  return b;
}

}  // namespace ripsnav::testing
