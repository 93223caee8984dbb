// The bench's closed test mesh (issue 19): a box surface cut into k x k squares per face, pushed
// onto a sphere of radius kSphere, 12 k^2 triangles (k = 289: 1,002,252), so no large file is
// shipped. Shared by the mesh planning and rendering benchmarks.
#pragma once
#include <array>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include "geometry/types.hpp"
#include "maps/scenario.hpp"

namespace ripsnav::bench {

inline constexpr double kSphere = 15.0;

// The OFF file of the k-sphere (vertices shared, so the mesh is closed), written once.
inline std::string sphere_off(int k) {
  const std::string path = (std::filesystem::temp_directory_path() /
                            ("ripsnav_sphere_" + std::to_string(k) + ".off"))
                               .string();
  if (std::filesystem::exists(path)) return path;
  std::map<std::array<int, 3>, int> id;
  std::vector<Vec3> verts;
  std::vector<std::array<int, 3>> faces;
  auto vertex = [&](std::array<int, 3> g) {  // lattice point of the cube [-k, k]^3
    auto [it, fresh] = id.emplace(g, static_cast<int>(verts.size()));
    if (fresh) verts.push_back(Vec3(g[0], g[1], g[2]).normalized() * kSphere);
    return it->second;
  };
  for (int axis = 0; axis < 3; ++axis)
    for (int side = -1; side <= 1; side += 2) {
      const int u = (axis + 1) % 3, v = (axis + 2) % 3;
      auto g = [&](int i, int j) {
        std::array<int, 3> p{};
        p[axis] = side * k;
        p[u] = 2 * i - k;
        p[v] = 2 * j - k;
        return vertex(p);
      };
      for (int i = 0; i < k; ++i)
        for (int j = 0; j < k; ++j) {
          faces.push_back({g(i, j), g(i + 1, j), g(i + 1, j + 1)});
          faces.push_back({g(i, j), g(i + 1, j + 1), g(i, j + 1)});
        }
    }
  const std::string tmp = path + ".part";
  {
    std::ofstream out(tmp);
    out.precision(17);
    out << "OFF\n" << verts.size() << ' ' << faces.size() << " 0\n";
    for (const Vec3& p : verts) out << p.x() << ' ' << p.y() << ' ' << p.z() << '\n';
    for (const auto& f : faces) out << "3 " << f[0] << ' ' << f[1] << ' ' << f[2] << '\n';
  }
  std::filesystem::rename(tmp, path);
  return path;
}

// 35 robots (r = 1, R = 10) starting beside the sphere, flying past it to +x.
inline Scenario sphere_scenario(int k) {
  const std::string text = "dim: 3\nmap: {file: " + sphere_off(k) +
                           ", bounds: {min: [-60, -30, -30], max: [60, 50, 30]}}\n"
                           "radius: 10\ndelta: 1.5\n"
                           "robots: {count: 35, radius: 1.0, seed: 1, start: [-5, 24, 0]}\n"
                           "goal: {position: [40, 24, 0]}\nheuristic: euclidean\n";
  return parse_scenario(text, "mesh_scale_bench");
}

}  // namespace ripsnav::bench
