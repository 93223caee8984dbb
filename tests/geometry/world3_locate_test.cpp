// World3::locate (solid index, cell-local parity) against the brute-force location it replaced:
// every closed component's triangles against a fixed sequence of generic rays, every triangle
// for the boundary. Seeded random points, plus points on vertices, edges and faces and lattice
// points aligned with the faces (where axis rays are degenerate).
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "geometry/predicates.hpp"
#include "geometry/world.hpp"

namespace ripsnav {
namespace {

// ---- the reference: the former World3::locate --------------------------------------------

Vec3 ray_direction(int k) {
  const double g1 = 0.6180339887498949, g2 = 0.7548776662466927;
  const double u = std::fmod(0.2331 + k * g1, 1.0) * 2.0 - 1.0;
  const double v = std::fmod(0.4127 + k * g2, 1.0) * 2.0 - 1.0;
  const int axis = k % 3;
  Vec3 d;
  d[axis] = (k / 3) % 2 == 0 ? 1.0 : -1.0;
  d[(axis + 1) % 3] = u;
  d[(axis + 2) % 3] = v;
  return d;
}

enum class Crossing { None, Proper, OnTriangle, Degenerate };

Crossing cross(const Triangle3& t, const Vec3& p, const Vec3& q) {
  const Sign sp = orientation(t[0], t[1], t[2], p);
  const Sign sq = orientation(t[0], t[1], t[2], q);
  if (sp == Sign::Zero) {
    if (on_triangle(t, p)) return Crossing::OnTriangle;
    return sq == Sign::Zero ? Crossing::Degenerate : Crossing::None;
  }
  if (sq == Sign::Zero || sp == sq) return Crossing::None;
  const Sign e1 = orientation(p, q, t[0], t[1]);
  const Sign e2 = orientation(p, q, t[1], t[2]);
  const Sign e3 = orientation(p, q, t[2], t[0]);
  const bool pos = e1 == Sign::Positive || e2 == Sign::Positive || e3 == Sign::Positive;
  const bool neg = e1 == Sign::Negative || e2 == Sign::Negative || e3 == Sign::Negative;
  if (pos && neg) return Crossing::None;
  if (e1 == Sign::Zero || e2 == Sign::Zero || e3 == Sign::Zero) return Crossing::Degenerate;
  return Crossing::Proper;
}

PointLocation brute_locate(const World3& w, const Vec3& p) {
  for (const Triangle3& t : w.triangles())
    if (on_triangle(t, p)) return PointLocation::Boundary;
  for (const MeshComponent& c : w.components()) {
    if (!c.closed || !c.box.contains(p)) continue;
    int k = 0;
    for (; k < 64; ++k) {
      double len = (c.box.max - c.box.min).sum() + (p - c.box.min).cwiseAbs().sum() + 1.0;
      Vec3 q = p + len * ray_direction(k);
      while (c.box.contains(q)) len *= 2, q = p + len * ray_direction(k);
      bool odd = false, degenerate = false;
      for (std::uint32_t t = c.first; t < c.first + c.count && !degenerate; ++t) {
        const Crossing x = cross(w.triangles()[t], p, q);
        odd ^= x == Crossing::Proper;
        degenerate = x == Crossing::Degenerate;
      }
      if (degenerate) continue;
      if (odd) return PointLocation::Inside;
      break;
    }
    EXPECT_LT(k, 64);
  }
  return PointLocation::Outside;
}

// ---- worlds -------------------------------------------------------------------------------

// Closed box surface, each face cut into n x n squares of two triangles (outward orientation
// does not matter for parity).
void add_box(std::vector<Triangle3>& out, const Vec3& lo, const Vec3& hi, int n) {
  for (int axis = 0; axis < 3; ++axis)
    for (int side = 0; side < 2; ++side) {
      const int u = (axis + 1) % 3, v = (axis + 2) % 3;
      auto pt = [&](int i, int j) {
        Vec3 p;
        p[axis] = side ? hi[axis] : lo[axis];
        p[u] = lo[u] + (hi[u] - lo[u]) * i / n;
        p[v] = lo[v] + (hi[v] - lo[v]) * j / n;
        return p;
      };
      for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) {
          out.push_back({pt(i, j), pt(i + 1, j), pt(i + 1, j + 1)});
          out.push_back({pt(i, j), pt(i + 1, j + 1), pt(i, j + 1)});
        }
    }
}

void check_points(const World3& w, const std::vector<Vec3>& pts) {
  int by[3] = {0, 0, 0};
  for (const Vec3& p : pts) {
    const PointLocation want = brute_locate(w, p);
    ASSERT_EQ(w.locate(p), want) << p.transpose();
    ++by[static_cast<int>(want)];
  }
  // The sample must exercise all three answers.
  EXPECT_GT(by[0], 0);
  EXPECT_GT(by[1], 0);
  EXPECT_GT(by[2], 0);
}

std::vector<Vec3> surface_points(const World3& w, std::mt19937_64& rng, std::size_t n) {
  std::vector<Vec3> out;
  std::uniform_int_distribution<std::size_t> pick(0, w.triangles().size() - 1);
  for (std::size_t i = 0; i < n; ++i) {
    const Triangle3& t = w.triangles()[pick(rng)];
    out.push_back(t[i % 3]);                                      // vertex
    out.push_back((t[0] + t[1]) * 0.5);                           // edge
    out.push_back(t[0] * 0.25 + t[1] * 0.25 + t[2] * 0.5);        // face (dyadic: exact)
  }
  return out;
}

TEST(World3Locate, NestedOverlappingAndOpenComponentsMatchBruteForce) {
  std::vector<Triangle3> tris;
  add_box(tris, Vec3(-4, -4, -4), Vec3(4, 4, 4), 8);          // outer solid
  add_box(tris, Vec3(-2, -2, -2), Vec3(2, 2, 2), 4);          // nested: a cavity, still solid
  add_box(tris, Vec3(3, 3, 3), Vec3(6, 5, 7), 3);             // overlaps the outer one
  add_box(tris, Vec3(-7.5, -7, 5), Vec3(-5.5, -5, 7.25), 2);  // separate
  tris.push_back({Vec3(-7, 5, -7), Vec3(-5, 5, -7), Vec3(-6, 7, -6)});  // open sheet
  const World3 w = World3::create({Vec3(-8, -8, -8), Vec3(8, 8, 8)}, tris, "boxes");
  std::mt19937_64 rng(19);
  std::uniform_real_distribution<double> u(-8.5, 8.5);
  std::vector<Vec3> pts = surface_points(w, rng, 300);
  for (int i = 0; i < 3000; ++i) pts.emplace_back(u(rng), u(rng), u(rng));
  // Lattice points on the face planes and edge lines (degenerate axis rays).
  for (int i = -16; i <= 16; i += 3)
    for (int j = -16; j <= 16; j += 2)
      for (int k = -16; k <= 16; k += 5) pts.emplace_back(i / 2.0, j / 2.0, k / 2.0);
  check_points(w, pts);
}

TEST(World3Locate, VoxelBoxesLikeOctoMapMatchBruteForce) {
  // Random blocked voxels, each its own closed box grown by a margin (as the OctoMap loader).
  std::mt19937_64 rng(7);
  std::bernoulli_distribution blocked(0.3);
  std::vector<Triangle3> tris;
  const double res = 0.5, grow = std::ldexp(res, -20);
  for (int x = 0; x < 10; ++x)
    for (int y = 0; y < 8; ++y)
      for (int z = 0; z < 4; ++z)
        if (blocked(rng))
          add_box(tris, Vec3(x * res - grow, y * res - grow, z * res - grow),
                  Vec3((x + 1) * res + grow, (y + 1) * res + grow, (z + 1) * res + grow), 1);
  const World3 w = World3::create({Vec3(-1, -1, -1), Vec3(6, 5, 3)}, tris, "voxels");
  std::uniform_real_distribution<double> ux(-1, 6), uy(-1, 5), uz(-1, 3);
  std::vector<Vec3> pts = surface_points(w, rng, 300);
  for (int i = 0; i < 4000; ++i) pts.emplace_back(ux(rng), uy(rng), uz(rng));
  for (int i = 0; i < 20; ++i)
    for (int j = 0; j < 16; ++j)
      for (int k = 0; k < 8; ++k) pts.emplace_back(i * 0.25, j * 0.25, k * 0.25);
  check_points(w, pts);
}

TEST(World3Locate, CurvedClosedMeshMatchesBruteForce) {
  // A subdivided box pushed onto a sphere: vertices of no special alignment.
  std::vector<Triangle3> box;
  add_box(box, Vec3(-1, -1, -1), Vec3(1, 1, 1), 12);
  std::vector<Triangle3> tris;
  for (Triangle3 t : box) {
    for (Vec3& v : t) v = v.normalized() * 3.0 + Vec3(0.1, -0.2, 0.3);
    tris.push_back(t);
  }
  const World3 w = World3::create({Vec3(-4, -4, -4), Vec3(4, 4, 4)}, tris, "sphere");
  ASSERT_TRUE(w.all_closed());
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-4, 4);
  std::vector<Vec3> pts;
  for (const Triangle3& t : w.triangles()) pts.push_back(t[0]);  // every vertex
  for (int i = 0; i < 4000; ++i) pts.emplace_back(u(rng), u(rng), u(rng));
  check_points(w, pts);
}

}  // namespace
}  // namespace ripsnav
