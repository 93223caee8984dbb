#include "maps/generators.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <set>
#include <vector>

#include "geometry/predicates.hpp"
#include "maps/free_space.hpp"

namespace ripsnav {
namespace {

// Raw bytes of every obstacle coordinate, in order.
std::vector<unsigned char> bytes_of(const World2& w) {
  std::vector<unsigned char> out;
  auto put = [&](double v) {
    unsigned char b[sizeof v];
    std::memcpy(b, &v, sizeof v);
    out.insert(out.end(), b, b + sizeof v);
  };
  for (const Polygon& p : w.obstacles())
    for (const Vec2& v : p.outer) {
      put(v.x());
      put(v.y());
    }
  return out;
}

std::vector<unsigned char> bytes_of(const World3& w) {
  std::vector<unsigned char> out;
  for (const Triangle3& t : w.triangles())
    for (const Vec3& v : t)
      for (int k = 0; k < 3; ++k) {
        unsigned char b[sizeof(double)];
        const double x = v[k];
        std::memcpy(b, &x, sizeof x);
        out.insert(out.end(), b, b + sizeof x);
      }
  return out;
}

FreeSpaceDef fine(int dim) {
  FreeSpaceDef d;
  d.cell = dim == 2 ? 0.25 : 0.5;
  d.max_cells = std::size_t{1} << 26;
  return d;
}

// ---- free_space on hand-built worlds ----

// [0,100]^2 with a wall y in [48,52] across the whole width, leaving a gap x in [45,55].
World2 gap_world(bool with_gap) {
  std::vector<Polygon> polys;
  auto rect = [](double x0, double y0, double x1, double y1) {
    Polygon p;
    p.outer = {Vec2(x0, y0), Vec2(x1, y0), Vec2(x1, y1), Vec2(x0, y1)};
    return p;
  };
  if (with_gap) {
    polys.push_back(rect(-1, 48, 45, 52));
    polys.push_back(rect(55, 48, 101, 52));
  } else {
    polys.push_back(rect(-1, 48, 101, 52));
  }
  return World2::create({Vec2(0, 0), Vec2(100, 100)}, std::move(polys), "gap");
}

TEST(FreeSpace, GapOfWidthTenPassesRadiusTwoAndBlocksRadiusSix) {
  const auto g = ClearanceGrid2::from_world(gap_world(true), fine(2));
  const Vec2 a(50, 10), b(50, 90);
  EXPECT_EQ(g.surely_connected(a, b, 2.0), Reach::Connected);
  EXPECT_EQ(g.possibly_connected(a, b, 2.0), Reach::Connected);
  // Half-width 5: radius 6 cannot pass, whatever the grid.
  EXPECT_EQ(g.possibly_connected(a, b, 6.0), Reach::Disconnected);
  EXPECT_EQ(g.surely_connected(a, b, 6.0), Reach::Disconnected);
}

TEST(FreeSpace, ClosedWallDisconnectsEvenATinyBody) {
  const auto g = ClearanceGrid2::from_world(gap_world(false), fine(2));
  // Cuts are provable only for bodies wider than the cell's half diagonal (0.18 here).
  EXPECT_EQ(g.possibly_connected(Vec2(50, 10), Vec2(50, 90), 0.2), Reach::Disconnected);
  // Same side of the wall: connected.
  EXPECT_EQ(g.surely_connected(Vec2(10, 10), Vec2(90, 30), 1.0), Reach::Connected);
}

TEST(FreeSpace, StartAndGoalClearanceAndBounds) {
  const auto g = ClearanceGrid2::from_world(gap_world(true), fine(2));
  EXPECT_EQ(g.surely_connected(Vec2(50, 50), Vec2(50, 90), 1.0), Reach::Connected);  // in the gap
  EXPECT_EQ(g.surely_connected(Vec2(20, 50), Vec2(50, 90), 1.0), Reach::StartBlocked);   // in wall
  EXPECT_EQ(g.surely_connected(Vec2(50, 10), Vec2(50, 99.5), 1.0), Reach::GoalBlocked);  // bounds
  EXPECT_EQ(g.surely_connected(Vec2(-5, 10), Vec2(50, 90), 1.0), Reach::StartBlocked);   // outside
  EXPECT_TRUE(g.surely_clear(Vec2(50, 20), 10.0));
  EXPECT_FALSE(g.surely_clear(Vec2(20, 45), 3.5));  // 3 from the wall
}

TEST(FreeSpace, BoxesMatchPolygons) {
  // The same gap world given as boxes gives the same answers.
  const std::vector<Aabb2> boxes{{Vec2(-1, 48), Vec2(45, 52)}, {Vec2(55, 48), Vec2(101, 52)}};
  const auto g = ClearanceGrid2::from_boxes({Vec2(0, 0), Vec2(100, 100)}, boxes, fine(2));
  EXPECT_EQ(g.surely_connected(Vec2(50, 10), Vec2(50, 90), 2.0), Reach::Connected);
  EXPECT_EQ(g.possibly_connected(Vec2(50, 10), Vec2(50, 90), 6.0), Reach::Disconnected);
}

TEST(FreeSpace, ThreeDimensionalOpening) {
  // Slab z in [18,22] over [0,40]^2 with a 6x6 opening at [17,23]^2.
  const std::vector<Aabb3> slab{{Vec3(-1, -1, 18), Vec3(17, 41, 22)},
                                {Vec3(23, -1, 18), Vec3(41, 41, 22)},
                                {Vec3(17, -1, 18), Vec3(23, 17, 22)},
                                {Vec3(17, 23, 18), Vec3(23, 41, 22)}};
  const auto g = ClearanceGrid3::from_boxes({Vec3(0, 0, 0), Vec3(40, 40, 40)}, slab, fine(3));
  const Vec3 a(20, 20, 5), b(20, 20, 35);
  EXPECT_EQ(g.surely_connected(a, b, 1.0), Reach::Connected);
  EXPECT_EQ(g.possibly_connected(a, b, 4.0), Reach::Disconnected);
}

TEST(FreeSpace, GridGrowsToFitTheBudget) {
  FreeSpaceDef d;
  d.cell = 0.01;
  d.max_cells = 10000;
  const auto g = ClearanceGrid2::from_world(gap_world(true), d);
  EXPECT_LE(g.dims()[0] * g.dims()[1], 10000);
  EXPECT_GT(g.cell(), 0.99);
}

TEST(UnionMeasure, HandBuiltAreasAndVolumes) {
  const Aabb2 clip{Vec2(0, 0), Vec2(10, 10)};
  const std::vector<Aabb2> two{{Vec2(0, 0), Vec2(2, 2)}, {Vec2(1, 1), Vec2(3, 3)}};
  EXPECT_EQ(union_measure(clip, two), 7.0);
  const std::vector<Aabb2> nested{{Vec2(0, 0), Vec2(4, 4)}, {Vec2(1, 1), Vec2(2, 2)}};
  EXPECT_EQ(union_measure(clip, nested), 16.0);
  const std::vector<Aabb2> clipped{{Vec2(-5, -5), Vec2(1, 2)}, {Vec2(9, 9), Vec2(20, 20)}};
  EXPECT_EQ(union_measure(clip, clipped), 3.0);
  EXPECT_EQ(union_measure(clip, std::vector<Aabb2>{}), 0.0);
  const Aabb3 clip3{Vec3(0, 0, 0), Vec3(10, 10, 10)};
  const std::vector<Aabb3> cubes{{Vec3(0, 0, 0), Vec3(2, 2, 2)}, {Vec3(1, 1, 1), Vec3(3, 3, 3)}};
  EXPECT_EQ(union_measure(clip3, cubes), 15.0);
}

// ---- generators ----

TEST(Generators, CatalogueAndFrames) {
  std::set<std::string> names;
  for (const auto& b : builtin_maps()) names.insert(std::string(b.name));
  EXPECT_EQ(names,
            (std::set<std::string>{"thesis-free", "thesis-sparse", "thesis-dense", "rooms", "maze",
                                   "3d-free", "3d-sparse", "3d-window", "3d-dense"}));
  const BuiltinFrame f = builtin_frame(*find_builtin("thesis-dense"), 2.0);
  EXPECT_EQ(f.start, (std::vector<double>{0, 0}));
  EXPECT_EQ(f.goal, (std::vector<double>{300, 500}));
  EXPECT_EQ(f.R, 10.0);
  EXPECT_EQ(f.r, 1.0);
  const BuiltinFrame f3 = builtin_frame(*find_builtin("3d-window"), 1.0);
  EXPECT_EQ(f3.goal, (std::vector<double>{60, 60, 60}));
  EXPECT_FALSE(find_builtin("thesis-medium").has_value());
}

TEST(Generators, ErrorsAreTyped) {
  auto issue = [](const GeneratorDef& d) {
    try {
      generate(d);
    } catch (const GeneratorError& e) {
      return e.issue;
    }
    return GeneratorIssue::ChecksFailed;  // not reached when the test passes
  };
  EXPECT_EQ(issue({"nope", 1, 1.0}), GeneratorIssue::UnknownName);
  EXPECT_EQ(issue({"thesis-dense", 1, 0.1}), GeneratorIssue::BadScale);
  EXPECT_EQ(issue({"thesis-dense", 1, 11.0}), GeneratorIssue::BadScale);
  EXPECT_EQ(issue({"3d-window", 1, 2.5}), GeneratorIssue::BadScale);
  EXPECT_EQ(issue({"thesis-dense", 1, std::nan("")}), GeneratorIssue::BadScale);
  EXPECT_THROW(generate3({"thesis-dense", 1, 1.0}), GeneratorError);
}

TEST(Generators, SameSeedSameBytesOtherSeedOtherMap2D) {
  for (const char* name : {"thesis-sparse", "thesis-dense"}) {
    const auto a = generate2({name, 7, 1.0});
    const auto b = generate2({name, 7, 1.0});
    const auto c = generate2({name, 8, 1.0});
    EXPECT_EQ(bytes_of(a.world), bytes_of(b.world)) << name;
    EXPECT_NE(bytes_of(a.world), bytes_of(c.world)) << name;
    EXPECT_EQ(a.occupied_fraction, b.occupied_fraction);
    EXPECT_NEAR(a.occupied_fraction, c.occupied_fraction, 0.02);
  }
}

TEST(Generators, SameSeedSameBytes3D) {
  const auto a = generate3({"3d-dense", 5, 1.0});
  const auto b = generate3({"3d-dense", 5, 1.0});
  const auto c = generate3({"3d-dense", 6, 1.0});
  EXPECT_EQ(bytes_of(a.world), bytes_of(b.world));
  EXPECT_NE(bytes_of(a.world), bytes_of(c.world));
}

TEST(Generators, FreeMapsAreEmpty) {
  const auto g = generate2({"thesis-free", 3, 1.0});
  EXPECT_TRUE(g.world.obstacles().empty());
  EXPECT_EQ(g.occupied_fraction, 0.0);
  EXPECT_EQ(g.world.bounds().min, Vec2(-30, -30));
  EXPECT_EQ(g.world.bounds().max, Vec2(180, 280));
  EXPECT_EQ(g.goal, Vec2(150, 250));
  const auto g3 = generate3({"3d-free", 3, 1.0});
  EXPECT_TRUE(g3.world.triangles().empty());
  EXPECT_EQ(g3.world.bounds().max, Vec3(80, 80, 80));
}

// Density within +-2pp of the target, measured exactly (and independently recomputed here).
TEST(Generators, DensityWithinTwoPointsForSeveralSeeds2D) {
  for (const char* name : {"thesis-sparse", "thesis-dense"}) {
    const double target = find_builtin(name)->target_fraction;
    for (std::uint64_t seed = 1; seed <= 5; ++seed) {
      const auto g = generate2({name, seed, 1.0});
      const Aabb2& B = g.world.bounds();
      const double area = (B.max - B.min).prod();
      EXPECT_EQ(g.occupied_fraction, union_measure(B, g.boxes) / area) << name << " " << seed;
      ASSERT_TRUE(g.world.occupied_fraction().has_value());
      EXPECT_EQ(*g.world.occupied_fraction(), g.occupied_fraction);
      EXPECT_NEAR(g.occupied_fraction, target, 0.02) << name << " seed " << seed;
      EXPECT_EQ(g.boxes.size(), g.world.obstacles().size());
    }
  }
}

TEST(Generators, DensityWithinTwoPoints3D) {
  for (const char* name : {"3d-sparse", "3d-dense"}) {
    const double target = find_builtin(name)->target_fraction;
    for (std::uint64_t seed = 1; seed <= 2; ++seed) {
      const auto g = generate3({name, seed, 1.0});
      EXPECT_NEAR(g.occupied_fraction, target, 0.02) << name << " seed " << seed;
      EXPECT_EQ(g.occupied_fraction, union_measure(g.world.bounds(), g.boxes) / 1e6);
    }
  }
}

// Start and goal regions: no obstacle point within the clear radius (checked exactly on the
// boxes), and both connected for a body of radius r.
TEST(Generators, StartGoalClearAndConnected2D) {
  for (const char* name : {"thesis-sparse", "thesis-dense"})
    for (std::uint64_t seed = 1; seed <= 3; ++seed) {
      const auto g = generate2({name, seed, 1.0});
      EXPECT_EQ(g.start_clear_radius, 20.0);
      EXPECT_EQ(g.goal_clear_radius, 10.0);
      for (const Aabb2& b : g.boxes) {
        EXPECT_GT((g.start.cwiseMax(b.min).cwiseMin(b.max) - g.start).squaredNorm(), 400.0);
        EXPECT_GT((g.goal.cwiseMax(b.min).cwiseMin(b.max) - g.goal).squaredNorm(), 100.0);
      }
      EXPECT_FALSE(g.world.in_obstacle(g.start));
      EXPECT_FALSE(g.world.in_obstacle(g.goal));
      const auto grid = ClearanceGrid2::from_world(g.world, fine(2));
      EXPECT_EQ(grid.surely_connected(g.start, g.goal, g.r), Reach::Connected) << name << seed;
    }
}

// The dense map's corridor: passable after eroding by r, cut after eroding by 4r, and the wall
// has exactly one gap, 5 units wide, at s = 1.
TEST(Generators, DenseCorridorPassableAtRCutAtFourR) {
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    const auto g = generate2({"thesis-dense", seed, 1.0});
    const auto grid = ClearanceGrid2::from_world(g.world, fine(2));
    EXPECT_EQ(grid.surely_connected(g.start, g.goal, g.r), Reach::Connected);
    EXPECT_EQ(grid.possibly_connected(g.start, g.goal, 4 * g.r), Reach::Disconnected);
    // Wall pieces: the boxes reaching past the bounds, y in [122,128].
    std::vector<Aabb2> wall;
    for (const Aabb2& b : g.boxes)
      if (b.min.y() == 122 && b.max.y() == 128) wall.push_back(b);
    ASSERT_EQ(wall.size(), 2u);
    EXPECT_EQ(wall[0].min.x(), -31);
    EXPECT_EQ(wall[1].max.x(), 181);
    EXPECT_EQ(wall[1].min.x() - wall[0].max.x(), 5);
    // The corridor's centre line is free in the world itself.
    const double cx = wall[0].max.x() + 2.5;
    EXPECT_TRUE(g.world.in_free_space(Vec2(cx, 125)));
    EXPECT_TRUE(g.world.in_obstacle(Vec2(cx - 2.5, 125)));
  }
}

TEST(Generators, ScaleFourBiggerWorldSameDensity) {
  const auto g1 = generate2({"thesis-dense", 2, 1.0});
  const auto g4 = generate2({"thesis-dense", 2, 4.0});
  EXPECT_EQ(g4.world.bounds().min, Vec2(-120, -120));
  EXPECT_EQ(g4.world.bounds().max, Vec2(720, 1120));
  EXPECT_EQ(g4.start, Vec2(0, 0));
  EXPECT_EQ(g4.goal, Vec2(600, 1000));
  EXPECT_NEAR(g4.occupied_fraction, 0.30, 0.02);
  EXPECT_NEAR(g4.occupied_fraction, g1.occupied_fraction, 0.02);
  // Obstacle sizes stay the same: only their number grows.
  double max_side = 0;
  for (const Aabb2& b : g4.boxes)
    if (b.max.y() - b.min.y() != 6) max_side = std::max(max_side, (b.max - b.min).maxCoeff());
  EXPECT_LE(max_side, 20.0);
  EXPECT_GT(g4.boxes.size(), 10 * g1.boxes.size());
  FreeSpaceDef d = fine(2);
  d.max_cells = std::size_t{1} << 25;
  const auto grid = ClearanceGrid2::from_world(g4.world, d);
  EXPECT_EQ(grid.surely_connected(g4.start, g4.goal, 1.0), Reach::Connected);
  EXPECT_EQ(grid.possibly_connected(g4.start, g4.goal, 4.0), Reach::Disconnected);
  // Four corridors in the wall at s = 4.
  int pieces = 0;
  for (const Aabb2& b : g4.boxes)
    pieces += b.max.y() - b.min.y() == 6 && b.max.x() - b.min.x() > 20;
  EXPECT_EQ(pieces, 5);
}

TEST(Generators, SparseScaleFourSameDensity) {
  const auto g = generate2({"thesis-sparse", 1, 4.0});
  EXPECT_NEAR(g.occupied_fraction, 0.10, 0.02);
  EXPECT_EQ(g.goal, Vec2(600, 1000));
}

TEST(Generators, WindowExists3D) {
  const auto g = generate3({"3d-window", 1, 1.0});
  ASSERT_EQ(g.world.components().size(), 1u);
  EXPECT_TRUE(g.world.all_closed());
  EXPECT_EQ(g.world.triangles().size(), 32u);
  // Find the opening from the slab's four boxes: left/right pieces give x, front/back give y.
  ASSERT_EQ(g.boxes.size(), 4u);
  const double x0 = g.boxes[0].max.x(), x1 = g.boxes[1].min.x();
  const double y0 = g.boxes[2].max.y(), y1 = g.boxes[3].min.y();
  EXPECT_EQ(x1 - x0, 6);
  EXPECT_EQ(y1 - y0, 6);
  const Vec3 centre((x0 + x1) / 2, (y0 + y1) / 2, 30);
  EXPECT_EQ(g.world.locate(centre), PointLocation::Outside);
  EXPECT_EQ(g.world.locate(Vec3(x0 - 5, centre.y(), 30)), PointLocation::Inside);
  EXPECT_EQ(g.world.locate(Vec3(centre.x(), y1 + 5, 30)), PointLocation::Inside);
  EXPECT_EQ(g.world.locate(Vec3(centre.x(), centre.y(), 28)), PointLocation::Outside);
  EXPECT_EQ(g.world.locate(Vec3(x0, centre.y(), 30)), PointLocation::Boundary);
  const auto grid = ClearanceGrid3::from_boxes(g.world.bounds(), g.boxes, fine(3));
  EXPECT_EQ(grid.surely_connected(g.start, g.goal, g.r), Reach::Connected);
  EXPECT_EQ(grid.possibly_connected(g.start, g.goal, 4 * g.r), Reach::Disconnected);
  EXPECT_EQ(g.occupied_fraction, (100.0 * 100 * 4 - 6 * 6 * 4) / 1e6);  // the slab alone
}

// Boxes are closed, separate components with outward-facing triangles.
TEST(Generators, BoxMeshesClosedAndOutward3D) {
  const auto g = generate3({"3d-sparse", 4, 1.0});
  EXPECT_TRUE(g.world.all_closed());
  EXPECT_EQ(g.world.components().size(), g.boxes.size());
  EXPECT_EQ(g.world.triangles().size(), 12 * g.boxes.size());
  for (const MeshComponent& c : g.world.components()) {
    const Vec3 mid = (c.box.min + c.box.max) / 2;
    for (std::uint32_t t = c.first; t < c.first + c.count; ++t) {
      const Triangle3& tri = g.world.triangles()[t];
      EXPECT_EQ(orientation(tri[0], tri[1], tri[2], mid), Sign::Negative);
    }
    EXPECT_TRUE(g.world.in_obstacle(mid));  // Boundary when on another, overlapping box
  }
}

TEST(Generators, Dense3DHasTheWindowAndClearEnds) {
  const auto g = generate3({"3d-dense", 2, 1.0});
  EXPECT_TRUE(g.world.all_closed());
  EXPECT_FALSE(g.world.in_obstacle(g.start));
  EXPECT_FALSE(g.world.in_obstacle(g.goal));
  for (const Aabb3& b : g.boxes) {
    EXPECT_GT((g.start.cwiseMax(b.min).cwiseMin(b.max) - g.start).squaredNorm(), 225.0);
    EXPECT_GT((g.goal.cwiseMax(b.min).cwiseMin(b.max) - g.goal).squaredNorm(), 100.0);
  }
  const auto grid = ClearanceGrid3::from_boxes(g.world.bounds(), g.boxes, fine(3));
  EXPECT_EQ(grid.surely_connected(g.start, g.goal, 1.0), Reach::Connected);
  EXPECT_EQ(grid.possibly_connected(g.start, g.goal, 4.0), Reach::Disconnected);
}

}  // namespace
}  // namespace ripsnav
