#include "topology/complex_report.hpp"

#include <gtest/gtest.h>

#include <vector>

namespace ripsnav {
namespace {

const std::vector<Vec2> kTriangle{Vec2(0, 0), Vec2(4, 0), Vec2(2, 3)};

TEST(ComplexReport, TriangleSimplicesAndFences) {
  const auto rep = complex_report<2>(kTriangle, 5.0, 0.5, std::nullopt);
  EXPECT_EQ(rep.vertices, 3);
  EXPECT_EQ(rep.edges, (std::vector<std::array<int, 2>>{{0, 1}, {0, 2}, {1, 2}}));
  EXPECT_EQ(rep.triangles, (std::vector<std::array<int, 3>>{{0, 1, 2}}));
  EXPECT_TRUE(rep.tetrahedra.empty());
  ASSERT_EQ(rep.fences.size(), 3u);
  for (const auto& f : rep.fences) EXPECT_EQ(f.nodes.size(), 1u);  // one outer side each
  EXPECT_EQ(rep.fences[0].simplex, (std::array<int, 2>{0, 1}));
  EXPECT_LT(rep.fences[0].nodes[0].y(), 0.0);  // outside the lower edge
  EXPECT_FALSE(rep.frontier.has_value());      // no goal
  EXPECT_TRUE(rep.sensing_edges.empty());      // no world
}

TEST(ComplexReport, FrontierIsTheNodeNearestTheGoal) {
  const auto rep = complex_report<2>(kTriangle, 5.0, 0.5, Vec2(2, -100));
  ASSERT_TRUE(rep.frontier.has_value());
  EXPECT_EQ(rep.frontier->simplex, (std::array<int, 2>{0, 1}));
  EXPECT_EQ(rep.frontier->node, rep.fences[0].nodes[0]);
}

TEST(ComplexReport, AWallHidesOneCommunicationEdge) {
  // A thin wall between robots 0 and 1, below the lines to robot 2.
  Polygon wall;
  wall.outer = {Vec2(1.9, -1), Vec2(2.1, -1), Vec2(2.1, 1), Vec2(1.9, 1)};
  const World2 w = World2::create(Aabb2{Vec2(-10, -10), Vec2(20, 20)}, {wall}, "test wall");
  const auto rep = complex_report<2>(kTriangle, 5.0, 0.5, std::nullopt, &w, 0.25);
  EXPECT_EQ(rep.edges.size(), 3u);
  EXPECT_EQ(rep.sensing_edges, (std::vector<Edge>{{0, 2}, {1, 2}}));
}

TEST(ComplexReport, Tetrahedron3D) {
  const std::vector<Vec3> pts{Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(0, 0, 1)};
  const auto rep = complex_report<3>(pts, 2.0, 0.5, std::nullopt);
  EXPECT_EQ(rep.tetrahedra, (std::vector<std::array<int, 4>>{{0, 1, 2, 3}}));
  EXPECT_EQ(rep.triangles.size(), 4u);
  EXPECT_EQ(rep.fences.size(), 4u);  // every face of a lone tetrahedron is a fence
}

}  // namespace
}  // namespace ripsnav
