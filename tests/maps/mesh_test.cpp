#include "maps/mesh.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>
#include <set>

#include "maps/input_error.hpp"
#include "test_util.hpp"

namespace ripsnav {
namespace {

using test::expect_error;

const std::string kDir = std::string(RIPSNAV_TEST_DATA) + "/mesh3d/";

bool contains(const std::vector<std::string>& v, const std::string& a, const std::string& b) {
  for (const auto& s : v)
    if (s.find(a) != std::string::npos && s.find(b) != std::string::npos) return true;
  return false;
}

// Exact oracle for the cube [-0.5, 0.5]^3.
PointLocation cube_oracle(const Vec3& p) {
  const double m = p.cwiseAbs().maxCoeff();
  return m < 0.5    ? PointLocation::Inside
         : m == 0.5 ? PointLocation::Boundary
                    : PointLocation::Outside;
}

void check_unit_cube(const MeshWorld& m) {
  EXPECT_EQ(m.facets_read, 12u);
  EXPECT_EQ(m.degenerate_dropped, 0u);
  EXPECT_EQ(m.open_components, 0u);
  EXPECT_TRUE(m.warnings.empty());
  ASSERT_EQ(m.world.components().size(), 1u);
  const MeshComponent& c = m.world.components()[0];
  EXPECT_TRUE(c.closed);
  EXPECT_EQ(c.count, 12u);
  EXPECT_EQ(c.boundary_edges, 0u);
  EXPECT_EQ(c.box.min, Vec3(-0.5, -0.5, -0.5));
  EXPECT_EQ(c.box.max, Vec3(0.5, 0.5, 0.5));
  EXPECT_EQ(m.world.bounds().min, Vec3(-0.75, -0.75, -0.75));  // margin 0.25 x extent 1
  EXPECT_EQ(m.world.bounds().max, Vec3(0.75, 0.75, 0.75));
  EXPECT_EQ(m.world.locate(Vec3(0, 0, 0)), PointLocation::Inside);
  EXPECT_EQ(m.world.locate(Vec3(0.5, 0, 0)), PointLocation::Boundary);
  EXPECT_EQ(m.world.locate(Vec3(0.5, 0.5, 0.5)), PointLocation::Boundary);
  EXPECT_EQ(m.world.locate(Vec3(0.6, 0, 0)), PointLocation::Outside);
  EXPECT_EQ(m.world.locate(Vec3(0.5, 0.75, 0)), PointLocation::Outside);  // in a face's plane
  // Seeded property: points on a 1/8 lattice hit faces, edges, vertices and their planes.
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> k(-8, 8);
  for (int i = 0; i < 600; ++i) {
    const Vec3 p(k(rng) / 8.0, k(rng) / 8.0, k(rng) / 8.0);
    EXPECT_EQ(m.world.locate(p), cube_oracle(p)) << p.transpose();
  }
}

TEST(Mesh, CubeOff) {
  const MeshWorld m = load_mesh(kDir + "Cube.off");
  EXPECT_EQ(m.format, MeshFormat::Off);
  check_unit_cube(m);
}

TEST(Mesh, BoxObj) {
  const MeshWorld m = load_mesh(kDir + "box.obj");
  EXPECT_EQ(m.format, MeshFormat::Obj);
  check_unit_cube(m);
}

TEST(Mesh, SpiderAsciiStlIsOpenWithDegenerateFacets) {
  const MeshWorld m = load_mesh(kDir + "Spider_ascii.stl");
  EXPECT_EQ(m.format, MeshFormat::StlAscii);
  // Counted independently (exact rational cross products, vertices merged by value):
  // 1368 facets, 56 collinear; 18 vertex-connected components, 4 of them open with 24, 24, 12
  // and 12 boundary edges and no non-manifold edge.
  EXPECT_EQ(m.facets_read, 1368u);
  EXPECT_EQ(m.degenerate_dropped, 56u);
  EXPECT_EQ(m.world.triangles().size(), 1312u);
  EXPECT_EQ(m.world.components().size(), 18u);
  EXPECT_EQ(m.open_components, 4u);
  std::uint32_t boundary = 0, nonmanifold = 0, total = 0;
  for (const auto& c : m.world.components()) {
    boundary += c.boundary_edges;
    nonmanifold += c.nonmanifold_edges;
    total += c.count;
    EXPECT_EQ(c.closed, c.boundary_edges == 0);
  }
  EXPECT_EQ(boundary, 72u);
  EXPECT_EQ(nonmanifold, 0u);
  EXPECT_EQ(total, 1312u);
  EXPECT_EQ(m.world.components()[0].count, 80u);
  EXPECT_FALSE(m.world.all_closed());
  EXPECT_TRUE(contains(m.warnings, "Spider_ascii.stl", "open mesh: 4 of 18 components"));
  EXPECT_TRUE(contains(m.warnings, "Spider_ascii.stl", "dropped 56 of 1368"));
  // Box (-3.114895, -4, -1.649329)..(3.114895, 4, 1.649329), margin 0.25 x 8.
  EXPECT_EQ(m.world.bounds().min, Vec3(-3.114895 - 2.0, -6, -1.649329 - 2.0));
  EXPECT_EQ(m.world.bounds().max, Vec3(3.114895 + 2.0, 6, 1.649329 + 2.0));
}

TEST(Mesh, InvalidFiles) {
  InputError e = expect_error([] { load_mesh(kDir + "invalid/empty.off"); });
  EXPECT_EQ(e.file, kDir + "invalid/empty.off");
  EXPECT_EQ(e.line, 1);
  EXPECT_NE(e.message.find("empty"), std::string::npos);

  e = expect_error([] { load_mesh(kDir + "invalid/malformed.obj"); });
  EXPECT_EQ(e.line, 23);  // "f 4 12 2 1": only 8 vertices
  EXPECT_EQ(e.col, 5);
  EXPECT_NE(e.message.find("12"), std::string::npos);

  e = expect_error([] { load_mesh(kDir + "nope.off"); });
  EXPECT_NE(e.message.find("cannot open"), std::string::npos);
  e = expect_error([] { load_mesh(kDir + "Cube.ply"); });
  EXPECT_NE(e.message.find("mesh format"), std::string::npos);
}

// Faces between filled and empty voxels, two triangles per unit square.
std::vector<Triangle3> voxel_surface(const std::set<std::array<int, 3>>& filled) {
  std::vector<Triangle3> tris;
  for (const auto& v : filled)
    for (int axis = 0; axis < 3; ++axis)
      for (int dir : {-1, 1}) {
        auto n = v;
        n[axis] += dir;
        if (filled.count(n)) continue;
        const int u = (axis + 1) % 3, w = (axis + 2) % 3;
        std::array<Vec3, 4> q;
        for (int c = 0; c < 4; ++c) {
          Vec3 p(v[0], v[1], v[2]);
          p[axis] += dir > 0 ? 1 : 0;
          p[u] += (c == 1 || c == 2) ? 1 : 0;
          p[w] += (c >= 2) ? 1 : 0;
          q[c] = p;
        }
        tris.push_back({q[0], q[1], q[2]});
        tris.push_back({q[0], q[2], q[3]});
      }
  return tris;
}

PointLocation voxel_oracle(const std::set<std::array<int, 3>>& filled, const Vec3& p) {
  std::array<std::vector<int>, 3> idx;
  for (int a = 0; a < 3; ++a) {
    const double f = std::floor(p[a]);
    idx[a].push_back(static_cast<int>(f));
    if (f == p[a]) idx[a].push_back(static_cast<int>(f) - 1);
  }
  int in = 0, out = 0;
  for (int x : idx[0])
    for (int y : idx[1])
      for (int z : idx[2]) (filled.count({x, y, z}) ? in : out) += 1;
  return out == 0  ? PointLocation::Inside
         : in == 0 ? PointLocation::Outside
                   : PointLocation::Boundary;
}

TEST(Mesh, VoxelRingHasAHole) {
  std::set<std::array<int, 3>> ring;
  for (int x = 0; x < 3; ++x)
    for (int y = 0; y < 3; ++y)
      if (x != 1 || y != 1) ring.insert({x, y, 0});
  MeshSoup soup;
  soup.triangles = voxel_surface(ring);
  soup.facets_read = soup.triangles.size();
  const MeshWorld m = mesh_to_world(soup, "ring");
  EXPECT_EQ(m.world.triangles().size(), 64u);
  ASSERT_EQ(m.world.components().size(), 1u);
  EXPECT_TRUE(m.world.components()[0].closed);
  EXPECT_EQ(m.world.locate(Vec3(1.5, 1.5, 0.5)), PointLocation::Outside);  // the hole
  EXPECT_EQ(m.world.locate(Vec3(0.5, 1.5, 0.5)), PointLocation::Inside);
  for (int i = -2; i <= 14; ++i)
    for (int j = -2; j <= 14; ++j)
      for (int k = -2; k <= 6; ++k) {
        const Vec3 p(i / 4.0, j / 4.0, k / 4.0);
        ASSERT_EQ(m.world.locate(p), voxel_oracle(ring, p)) << p.transpose();
      }
}

TEST(Mesh, ComponentsAndThinSurfaces) {
  // Two cubes touching at one corner form one component; a third apart is its own.
  std::set<std::array<int, 3>> a = {{0, 0, 0}}, b = {{1, 1, 1}}, c = {{5, 0, 0}};
  std::vector<Triangle3> tris = voxel_surface(a);
  for (const auto& t : voxel_surface(c)) tris.push_back(t);
  for (const auto& t : voxel_surface(b)) tris.push_back(t);
  // A single open square.
  tris.push_back({Vec3(0, 5, 0), Vec3(1, 5, 0), Vec3(1, 6, 0)});
  tris.push_back({Vec3(0, 5, 0), Vec3(1, 6, 0), Vec3(0, 6, 0)});
  MeshSoup soup;
  soup.triangles = tris;
  soup.facets_read = tris.size();
  const MeshWorld m = mesh_to_world(soup, "parts.obj");
  ASSERT_EQ(m.world.components().size(), 3u);
  const auto& comps = m.world.components();
  EXPECT_EQ(comps[0].count, 24u);  // cubes a and b (grouped, first triangle order kept)
  EXPECT_TRUE(comps[0].closed);
  EXPECT_EQ(comps[1].count, 12u);  // cube c
  EXPECT_EQ(comps[1].first, 24u);
  EXPECT_TRUE(comps[1].closed);
  EXPECT_FALSE(comps[2].closed);
  EXPECT_EQ(comps[2].boundary_edges, 4u);
  EXPECT_EQ(m.open_components, 1u);
  EXPECT_TRUE(contains(m.warnings, "parts.obj", "thin surface"));
  EXPECT_EQ(m.world.locate(Vec3(1.5, 1.5, 1.5)), PointLocation::Inside);
  EXPECT_EQ(m.world.locate(Vec3(5.5, 0.5, 0.5)), PointLocation::Inside);
  EXPECT_EQ(m.world.locate(Vec3(0.5, 5.5, 0)), PointLocation::Boundary);  // on the sheet
  EXPECT_EQ(m.world.locate(Vec3(0.5, 5.5, 0.25)), PointLocation::Outside);
  // Already grouped: create() keeps the order.
  const World3 again = World3::create(m.world.bounds(), m.world.triangles(), "x");
  EXPECT_EQ(again.triangles(), m.world.triangles());
}

std::string binary_stl(const std::vector<Triangle3>& tris, const std::string& header) {
  std::string out = header;
  out.resize(80, ' ');
  auto put32 = [&](std::uint32_t v) {
    for (int i = 0; i < 4; ++i) out += static_cast<char>((v >> (8 * i)) & 0xff);
  };
  put32(static_cast<std::uint32_t>(tris.size()));
  for (const auto& t : tris) {
    for (int i = 0; i < 3; ++i) put32(0);
    for (const auto& v : t)
      for (int a = 0; a < 3; ++a) {
        float f = static_cast<float>(v[a]);
        std::uint32_t bits;
        std::memcpy(&bits, &f, 4);
        put32(bits);
      }
    out += std::string(2, '\0');
  }
  return out;
}

std::string ascii_stl(const std::vector<Triangle3>& tris) {
  std::string out = "solid cube\n";
  char buf[128];
  for (const auto& t : tris) {
    out += "  facet normal 0 0 0\n    outer loop\n";
    for (const auto& v : t) {
      std::snprintf(buf, sizeof buf, "      vertex %.17g %.17g %.17g\n", v[0], v[1], v[2]);
      out += buf;
    }
    out += "    endloop\n  endfacet\n";
  }
  return out + "endsolid cube\n";
}

TEST(Mesh, BinaryStlEvenWithSolidHeader) {
  const std::vector<Triangle3> cube = voxel_surface({{0, 0, 0}});
  const std::string bin = binary_stl(cube, "solid but actually binary");
  const MeshSoup b = parse_stl(bin, "b.stl");
  EXPECT_EQ(b.format, MeshFormat::StlBinary);
  EXPECT_EQ(b.triangles, cube);
  const MeshSoup a = parse_stl(ascii_stl(cube), "a.stl");
  EXPECT_EQ(a.format, MeshFormat::StlAscii);
  EXPECT_EQ(a.triangles, cube);
  EXPECT_TRUE(mesh_to_world(b, "b.stl").world.all_closed());

  // Wrong size and no "solid": neither format.
  InputError e = expect_error([&] { parse_stl(bin.substr(0, bin.size() - 1).substr(5), "c.stl"); });
  EXPECT_NE(e.message.find("not an STL"), std::string::npos);
  e = expect_error([] { parse_stl("hello", "d.stl"); });
  EXPECT_NE(e.message.find("not an STL"), std::string::npos);
  // NaN coordinate.
  std::vector<Triangle3> bad = cube;
  bad[3][1].x() = std::nan("");
  e = expect_error([&] { parse_stl(binary_stl(bad, "x"), "e.stl"); });
  EXPECT_NE(e.message.find("facet 3"), std::string::npos);
}

TEST(Mesh, AsciiStlErrors) {
  auto err = [](const std::string& s) { return expect_error([&] { parse_stl(s, "s.stl"); }); };
  InputError e =
      err("solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nendloop\n");
  EXPECT_EQ(e.line, 6);
  EXPECT_NE(e.message.find("3 vertices"), std::string::npos);
  e = err("solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\n");
  EXPECT_EQ(e.line, 5);
  EXPECT_NE(e.message.find("truncated"), std::string::npos);
  e = err("solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 zero 0\n");
  EXPECT_EQ(e.line, 4);
  EXPECT_EQ(e.col, 10);
  e = err("solid x\nfacet normal 0 0 1\ninner loop\n");
  EXPECT_EQ(e.line, 3);
  const MeshSoup ok = parse_stl("solid x\nendsolid x\nsolid y\n", "s.stl");
  EXPECT_TRUE(ok.triangles.empty());
  EXPECT_TRUE(contains(ok.warnings, "s.stl:4", "endsolid"));
  e = expect_error([&] { mesh_to_world(ok, "s.stl"); });
  EXPECT_NE(e.message.find("no facets"), std::string::npos);
}

TEST(Mesh, ObjReferencesAndDegenerateFaces) {
  MeshSoup s =
      parse_obj("v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nf -4/1/1 -3/2/1 -2//1 -1\n", "q.obj");
  ASSERT_EQ(s.triangles.size(), 2u);
  EXPECT_EQ(s.triangles[0], (Triangle3{Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(1, 1, 0)}));
  EXPECT_EQ(s.triangles[1], (Triangle3{Vec3(0, 0, 0), Vec3(1, 1, 0), Vec3(0, 1, 0)}));

  s = parse_obj("v 0 0 0\nv 1 0 0\nv 2 0 0\nv 0 1 0\nf 1 2 3\nf 1 1 4\nf 1 2 4\nfoo bar\n",
                "d.obj");
  EXPECT_EQ(s.facets_read, 3u);
  EXPECT_EQ(s.degenerate_dropped, 2u);
  EXPECT_EQ(s.triangles.size(), 1u);
  ASSERT_EQ(s.warnings.size(), 1u);
  EXPECT_EQ(s.warnings[0], "d.obj:8:1: unsupported OBJ statement 'foo' ignored");
  const MeshWorld w = mesh_to_world(s, "d.obj");
  EXPECT_TRUE(contains(w.warnings, "d.obj", "dropped 2 of 3"));
  EXPECT_TRUE(contains(w.warnings, "d.obj", "open mesh"));

  auto err = [](const std::string& t) { return expect_error([&] { parse_obj(t, "e.obj"); }); };
  InputError e = err("v 0 0 0\nf 1 0 1\n");
  EXPECT_EQ(e.line, 2);
  EXPECT_EQ(e.col, 5);
  e = err("v 0 0 0\nv 1 0 0\nf 1 2 -3\n");
  EXPECT_EQ(e.line, 3);
  EXPECT_EQ(e.col, 7);
  e = err("v 0 0 0\nv 1 0 0\nf 1 2\n");
  EXPECT_EQ(e.line, 3);
  e = err("v 0 0\n");
  EXPECT_EQ(e.line, 1);
  e = err("v 0 0 nan\n");
  EXPECT_EQ(e.col, 7);
  e = err("v 0 0 1e13\n");
  EXPECT_NE(e.message.find("1e12"), std::string::npos);
  e = err("# nothing\n\n");
  EXPECT_NE(e.message.find("empty"), std::string::npos);
  e = err("v 0 0 0\nf 1 x 1\n");
  EXPECT_EQ(e.col, 5);
}

TEST(Mesh, OffVariantsAndLimits) {
  MeshSoup s = parse_off(
      "OFF 4 1 0 # counts on the header line\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n"
      "4 0 1 2 3 255 0 0\n",
      "a.off");
  EXPECT_EQ(s.triangles.size(), 2u);
  s = parse_off(
      "# comment first\nCOFF\n\n3 1 0\n0 0 0 1 1 1 1\n1 0 0 1 1 1 1\n0 1 0 1 1 1 1\n"
      "3 0 1 2\n",
      "c.off");
  EXPECT_EQ(s.triangles.size(), 1u);

  auto err = [](const std::string& t) { return expect_error([&] { parse_off(t, "e.off"); }); };
  InputError e = err("OFF\n100000000 1 0\n");
  EXPECT_EQ(e.line, 2);
  EXPECT_EQ(e.col, 1);
  EXPECT_NE(e.message.find("limit"), std::string::npos);
  e = err("OFF\n1000 1000 0\n0 0 0\n");  // refused before reading or allocating vertices
  EXPECT_EQ(e.line, 4);
  EXPECT_NE(e.message.find("truncated"), std::string::npos);
  e = err("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n");
  EXPECT_EQ(e.line, 6);
  EXPECT_EQ(e.col, 7);
  e = err("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n2 0 1\n");
  EXPECT_EQ(e.line, 6);
  e = err("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1\n");
  EXPECT_EQ(e.line, 6);
  e = err("OFF\n3 1 0\n0 0 0\n1 zz 0\n0 1 0\n3 0 1 2\n");
  EXPECT_EQ(e.line, 4);
  EXPECT_EQ(e.col, 3);
  e = err("4OFF\n");
  EXPECT_EQ(e.line, 1);
  e = err("OFF\n-3 1 0\n");
  EXPECT_EQ(e.line, 2);
  e = err("OFF\n");
  EXPECT_NE(e.message.find("truncated"), std::string::npos);
  e = err("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n2000 0 1\n");
  EXPECT_NE(e.message.find("1024"), std::string::npos);
}

TEST(Mesh, BoundsOptions) {
  MeshOptions opt;
  opt.relative_margin = 0;
  EXPECT_EQ(load_mesh(kDir + "Cube.off", opt).world.bounds().max, Vec3(0.5, 0.5, 0.5));
  opt.bounds = Aabb3{Vec3(-2, -2, -2), Vec3(3, 3, 3)};
  EXPECT_EQ(load_mesh(kDir + "Cube.off", opt).world.bounds().max, Vec3(3, 3, 3));
  opt.bounds = Aabb3{Vec3(0, 0, 0), Vec3(0, 3, 3)};
  EXPECT_THROW(load_mesh(kDir + "Cube.off", opt), InputError);
  opt.bounds.reset();
  opt.relative_margin = -1;
  EXPECT_THROW(load_mesh(kDir + "Cube.off", opt), InputError);
  // A flat mesh still gets a box of positive volume.
  MeshSoup flat = parse_obj("v 0 0 0\nv 4 0 0\nv 0 2 0\nf 1 2 3\n", "flat.obj");
  const MeshWorld w = mesh_to_world(flat, "flat.obj");
  EXPECT_EQ(w.world.bounds().min, Vec3(-1, -1, -1));
  EXPECT_EQ(w.world.bounds().max, Vec3(5, 3, 1));
}

}  // namespace
}  // namespace ripsnav
