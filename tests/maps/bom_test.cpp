// Text inputs with a UTF-8 byte-order mark (as some exporters write it) read like the same text
// without it; OFF header variants; one clear error line otherwise.
#include <gtest/gtest.h>

#include <string>

#include "maps/mesh.hpp"
#include "maps/movingai.hpp"
#include "maps/points_csv.hpp"
#include "maps/ros_map.hpp"
#include "maps/scenario.hpp"
#include "maps/world_json.hpp"
#include "test_util.hpp"

namespace ripsnav {
namespace {

using test::expect_error;

const std::string kBom = "\xEF\xBB\xBF";
const std::string kTetOff =
    "OFF\n4 4 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n";

void expect_same(const MeshSoup& a, const MeshSoup& b) {
  EXPECT_EQ(a.triangles, b.triangles);
  EXPECT_EQ(a.facets_read, b.facets_read);
  EXPECT_EQ(a.warnings, b.warnings);
}

TEST(Bom, Off) {
  const MeshSoup plain = parse_off(kTetOff, "t.off");
  ASSERT_EQ(plain.triangles.size(), 4u);
  expect_same(parse_off(kBom + kTetOff, "t.off"), plain);
}

TEST(Bom, Obj) {
  const std::string obj = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
  const MeshSoup plain = parse_obj(obj, "t.obj");
  ASSERT_EQ(plain.triangles.size(), 1u);
  expect_same(parse_obj(kBom + obj, "t.obj"), plain);
}

TEST(Bom, AsciiStl) {
  const std::string stl =
      "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\n"
      "endloop\nendfacet\nendsolid t\n";
  const MeshSoup plain = parse_stl(stl, "t.stl");
  ASSERT_EQ(plain.triangles.size(), 1u);
  expect_same(parse_stl(kBom + stl, "t.stl"), plain);
}

TEST(Bom, MovingAi) {
  const std::string map = "type octile\nheight 2\nwidth 3\nmap\n.@.\n..@\n";
  const MovingAiGrid plain = parse_movingai_grid(map, "m.map");
  const MovingAiGrid bom = parse_movingai_grid(kBom + map, "m.map");
  EXPECT_EQ(bom.width, 3);
  EXPECT_EQ(bom.height, 2);
  EXPECT_EQ(bom.blocked, plain.blocked);
  EXPECT_EQ(bom.blocked, (std::vector<std::uint8_t>{0, 1, 0, 0, 0, 1}));
}

TEST(Bom, RosYaml) {
  const std::string yaml =
      "image: m.pgm\nresolution: 0.1\norigin: [2.0, 3.0, 0.0]\noccupied_thresh: 0.65\n"
      "free_thresh: 0.196\nnegate: 0\n";
  std::vector<std::string> w1, w2;
  const RosMapMeta plain = parse_ros_map_yaml(yaml, "m.yaml", "/d", &w1);
  const RosMapMeta bom = parse_ros_map_yaml(kBom + yaml, "m.yaml", "/d", &w2);
  EXPECT_EQ(bom.image, "m.pgm");
  EXPECT_EQ(bom.image_path, plain.image_path);
  EXPECT_EQ(bom.resolution, 0.1);
  EXPECT_EQ(bom.origin, Vec2(2.0, 3.0));
  EXPECT_EQ(bom.image_line, 1);
  EXPECT_EQ(w2, w1);
}

TEST(Bom, ScenarioYaml) {
  const std::string yaml = "dim: 2\nmap: {builtin: thesis-dense}\nrobots: {count: 35}\n";
  const Scenario bom = parse_scenario(kBom + yaml, "s.yaml");
  EXPECT_EQ(bom.dim, 2);
  EXPECT_EQ(bom.robots.count, 35);
  EXPECT_EQ(resolved_yaml(bom), resolved_yaml(parse_scenario(yaml, "s.yaml")));
  // A later error still names its own line.
  const InputError e = expect_error([&] {
    parse_scenario(kBom + "dim: 2\nmap: {builtin: thesis-dense}\nrobots: {count: x}\n", "s.yaml");
  });
  EXPECT_EQ(e.line, 3);
}

TEST(Bom, PointsCsv) {
  const PointSet ps = parse_points_csv(kBom + "x,y\n1,2\n", "p.csv");
  ASSERT_EQ(ps.size(), 1u);
  EXPECT_EQ(ps.p2[0], Vec2(1, 2));
}

TEST(Bom, WorldJson) {
  const World3 w = World3::create({Vec3(-1, -1, -1), Vec3(2, 2, 2)},
                                  {{Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0)}}, "w");
  const std::string text = world_to_json(w);
  const AnyWorld back = parse_world_json(kBom + text, "w.json");
  ASSERT_TRUE(std::holds_alternative<World3>(back));
  EXPECT_EQ(world_to_json(std::get<World3>(back)), text);
  // A BOM anywhere else is not skipped: the JSON error names line 1.
  const InputError e = expect_error([&] { parse_world_json(" " + kBom + text, "w.json"); });
  EXPECT_EQ(e.file, "w.json");
  EXPECT_EQ(e.line, 1);
}

TEST(OffHeader, Variants) {
  const MeshSoup plain = parse_off(kTetOff, "t.off");
  // Counts glued to the keyword, as some exporters write, and on the header line.
  expect_same(parse_off("OFF4 4 0" + kTetOff.substr(kTetOff.find("\n0 0 0")), "t.off"), plain);
  expect_same(parse_off("OFF 4 4 0" + kTetOff.substr(kTetOff.find("\n0 0 0")), "t.off"), plain);
  expect_same(parse_off(kBom + "OFF4 4 0" + kTetOff.substr(kTetOff.find("\n0 0 0")), "t.off"),
              plain);
  // COFF: colours after each vertex; NOFF: normals after each vertex.
  const std::string coff =
      "COFF\n4 4 0\n0 0 0 1 0 0 1\n1 0 0 1 0 0 1\n0 1 0 1 0 0 1\n0 0 1 1 0 0 1\n"
      "3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n";
  expect_same(parse_off(coff, "c.off"), plain);
  const std::string noff =
      "NOFF 4 4 0\n0 0 0 -1 -1 -1\n1 0 0 1 0 0\n0 1 0 0 1 0\n0 0 1 0 0 1\n"
      "3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n";
  expect_same(parse_off(noff, "n.off"), plain);
  expect_same(parse_off("COFF4 4 0" + coff.substr(coff.find("\n0 0 0")), "c.off"), plain);
}

TEST(OffHeader, ErrorsNameFileLineAndWhatWasExpected) {
  auto err = [](const std::string& t) { return expect_error([&] { parse_off(t, "e.off"); }); };
  InputError e = err("OFFX 4 4 0\n");
  EXPECT_EQ(e.file, "e.off");
  EXPECT_EQ(e.line, 1);
  EXPECT_EQ(e.col, 1);
  EXPECT_NE(e.message.find("expected the 'OFF' header"), std::string::npos);
  EXPECT_NE(e.message.find("'OFFX'"), std::string::npos);
  e = err(kBom + "# c\nPLY 4 4 0\n");
  EXPECT_EQ(e.line, 2);
  EXPECT_NE(e.message.find("'PLY'"), std::string::npos);
  e = err("OFF8x 6 12\n");  // glued count that is not a count
  EXPECT_EQ(e.line, 1);
  EXPECT_EQ(e.col, 4);
  EXPECT_NE(e.message.find("vertex count"), std::string::npos);
  e = err("XOFF8 6 12\n");
  EXPECT_EQ(e.col, 1);
  EXPECT_NE(e.message.find("header"), std::string::npos);
  e = err("\xEF\xBB" "OFF\n4 4 0\n");  // a broken BOM is not skipped
  EXPECT_EQ(e.line, 1);
  EXPECT_NE(e.message.find("header"), std::string::npos);
  e = err("OFF4 4\n");  // truncated after the glued counts
  EXPECT_NE(e.message.find("truncated"), std::string::npos);
}

}  // namespace
}  // namespace ripsnav
