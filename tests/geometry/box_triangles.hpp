// Test helper: the closed box [lo, hi] as 12 outward triangles (two per face).
#pragma once
#include <vector>

#include "geometry/world.hpp"

namespace ripsnav::test {

inline std::vector<Triangle3> box_triangles(const Vec3& lo, const Vec3& hi) {
  auto v = [&](int i) {
    return Vec3((i & 1) ? hi[0] : lo[0], (i & 2) ? hi[1] : lo[1], (i & 4) ? hi[2] : lo[2]);
  };
  const int quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                           {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  std::vector<Triangle3> t;
  for (const auto& q : quads) {
    t.push_back({v(q[0]), v(q[1]), v(q[2])});
    t.push_back({v(q[0]), v(q[2]), v(q[3])});
  }
  return t;
}

}  // namespace ripsnav::test
