#include "maps/world_json.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <limits>
#include <random>

#include "maps/input_error.hpp"
#include "maps/mesh.hpp"
#include "maps/movingai.hpp"
#include "test_util.hpp"

namespace ripsnav {
namespace {

using test::expect_error;

const std::string kData = RIPSNAV_TEST_DATA;

template <int D>
bool same_bits(const Vec<D>& a, const Vec<D>& b) {
  return std::memcmp(a.data(), b.data(), sizeof(double) * D) == 0;
}

void expect_identical(const World2& a, const World2& b) {
  EXPECT_TRUE(same_bits<2>(a.bounds().min, b.bounds().min));
  EXPECT_TRUE(same_bits<2>(a.bounds().max, b.bounds().max));
  EXPECT_EQ(a.source(), b.source());
  ASSERT_EQ(a.occupied_fraction().has_value(), b.occupied_fraction().has_value());
  if (a.occupied_fraction()) {
    const double x = *a.occupied_fraction(), y = *b.occupied_fraction();
    EXPECT_EQ(std::memcmp(&x, &y, sizeof x), 0);
  }
  ASSERT_EQ(a.obstacles().size(), b.obstacles().size());
  for (std::size_t k = 0; k < a.obstacles().size(); ++k) {
    const Polygon &p = a.obstacles()[k], &q = b.obstacles()[k];
    ASSERT_EQ(p.outer.size(), q.outer.size());
    for (std::size_t i = 0; i < p.outer.size(); ++i)
      EXPECT_TRUE(same_bits<2>(p.outer[i], q.outer[i]));
    ASSERT_EQ(p.holes.size(), q.holes.size());
    for (std::size_t h = 0; h < p.holes.size(); ++h) {
      ASSERT_EQ(p.holes[h].size(), q.holes[h].size());
      for (std::size_t i = 0; i < p.holes[h].size(); ++i)
        EXPECT_TRUE(same_bits<2>(p.holes[h][i], q.holes[h][i]));
    }
  }
}

void expect_identical(const World3& a, const World3& b) {
  EXPECT_TRUE(same_bits<3>(a.bounds().min, b.bounds().min));
  EXPECT_TRUE(same_bits<3>(a.bounds().max, b.bounds().max));
  EXPECT_EQ(a.source(), b.source());
  ASSERT_EQ(a.triangles().size(), b.triangles().size());
  for (std::size_t t = 0; t < a.triangles().size(); ++t)
    for (int v = 0; v < 3; ++v) EXPECT_TRUE(same_bits<3>(a.triangles()[t][v], b.triangles()[t][v]));
  ASSERT_EQ(a.components().size(), b.components().size());
  for (std::size_t c = 0; c < a.components().size(); ++c) {
    EXPECT_EQ(a.components()[c].first, b.components()[c].first);
    EXPECT_EQ(a.components()[c].closed, b.components()[c].closed);
  }
}

TEST(WorldJson, ExactTextOfASmallWorld) {
  Polygon sq;
  sq.outer = {Vec2(0, 0), Vec2(0, 2), Vec2(2, 2), Vec2(2, 0)};    // CW: written CCW
  sq.holes = {{Vec2(0.5, 0.5), Vec2(1.5, 0.5), Vec2(1.5, 1.5)}};  // CCW: written CW
  Polygon tri;
  tri.outer = {Vec2(3, 0), Vec2(4, 0), Vec2(3, 0.1)};
  const World2 w = World2::create({Vec2(0, 0), Vec2(5, 3)}, {sq, tri}, "a \"quoted\" name", 0.25);
  const std::string expected =
      "{\n"
      "  \"schema\": 1,\n"
      "  \"dim\": 2,\n"
      "  \"bounds\": {\"min\": [0, 0], \"max\": [5, 3]},\n"
      "  \"obstacles\": [\n"
      "    {\"polygon\": [[2, 0], [2, 2], [0, 2], [0, 0]], \"holes\": [[[1.5, 1.5], [1.5, 0.5], "
      "[0.5, 0.5]]]},\n"
      "    {\"polygon\": [[3, 0], [4, 0], [3, 0.1]]}\n"
      "  ],\n"
      "  \"source\": \"a \\\"quoted\\\" name\",\n"
      "  \"occupied_fraction\": 0.25\n"
      "}\n";
  EXPECT_EQ(world_to_json(w), expected);

  const World3 w3 = World3::create({Vec3(0, 0, 0), Vec3(1, 1, 1)},
                                   {{Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0.5)}}, "m");
  EXPECT_EQ(world_to_json(w3),
            "{\n  \"schema\": 1,\n  \"dim\": 3,\n"
            "  \"bounds\": {\"min\": [0, 0, 0], \"max\": [1, 1, 1]},\n"
            "  \"triangles\": [\n    [[0, 0, 0], [1, 0, 0], [0, 1, 0.5]]\n  ],\n"
            "  \"source\": \"m\"\n}\n");
  const World2 empty = World2::create({Vec2(0, 0), Vec2(1, 1)}, {}, "");
  EXPECT_EQ(world_to_json(empty),
            "{\n  \"schema\": 1,\n  \"dim\": 2,\n"
            "  \"bounds\": {\"min\": [0, 0], \"max\": [1, 1]},\n"
            "  \"obstacles\": [],\n  \"source\": \"\"\n}\n");
}

TEST(WorldJson, RandomDoublesRoundTripBitForBit) {
  std::mt19937_64 rng(99);
  std::uniform_real_distribution<double> u(-1e6, 1e6);
  std::uniform_int_distribution<int> e(-300, 11);
  std::vector<Polygon> polys;
  for (int k = 0; k < 50; ++k) {
    // A random triangle at a random scale, plus awkward values.
    const double s = std::ldexp(1.0, e(rng) / 30);
    Polygon p;
    p.outer = {Vec2(u(rng) * s, u(rng) * s), Vec2(u(rng) * s, u(rng) * s),
               Vec2(u(rng) * s, u(rng) * s)};
    polys.push_back(p);
  }
  Polygon odd;
  odd.outer = {Vec2(-0.0, 0.1), Vec2(1.0 / 3, 1e-300), Vec2(123456789.123, 4.9e-324),
               Vec2(-1e12, 5e-324)};
  polys.push_back(odd);
  const World2 w = World2::create({Vec2(-1e12, -0.3), Vec2(1e12, 2.0 / 3)}, polys, "rand", 1.0 / 7);
  const std::string text = world_to_json(w);
  const AnyWorld back = parse_world_json(text, "mem.json");
  ASSERT_TRUE(std::holds_alternative<World2>(back));
  expect_identical(w, std::get<World2>(back));
  EXPECT_EQ(world_to_json(std::get<World2>(back)), text);
  EXPECT_NE(text.find("-0.0"), std::string::npos);  // the sign of zero survives
}

TEST(WorldJson, MovingAiWorldFileRoundTrip) {
  const MovingAiMap m = load_movingai(kData + "/movingai/den520d.map", {0.1, Vec2(0.3, -7.7)});
  const std::string path =
      (std::filesystem::temp_directory_path() / "ripsnav_world_json_test_den.json").string();
  write_world_json(path, m.world);
  const AnyWorld back = read_world_json(path);
  std::filesystem::remove(path);
  ASSERT_TRUE(std::holds_alternative<World2>(back));
  expect_identical(m.world, std::get<World2>(back));
}

TEST(WorldJson, MeshWorldRoundTrip) {
  const MeshWorld m = load_mesh(kData + "/mesh3d/Spider_ascii.stl");
  const std::string text = world_to_json(m.world);
  const AnyWorld back = parse_world_json(text, "spider.json");
  ASSERT_TRUE(std::holds_alternative<World3>(back));
  expect_identical(m.world, std::get<World3>(back));
  EXPECT_EQ(world_to_json(std::get<World3>(back)), text);
}

TEST(WorldJson, ReaderNormalisesOrientation) {
  const AnyWorld w = parse_world_json(
      R"({"schema": 1, "dim": 2, "bounds": {"min": [0, 0], "max": [4, 4]},
          "obstacles": [{"polygon": [[0, 0], [0, 1], [1, 1], [1, 0], [0, 0]]}]})",
      "o.json");
  const World2& w2 = std::get<World2>(w);
  ASSERT_EQ(w2.obstacles().size(), 1u);
  EXPECT_EQ(w2.obstacles()[0].outer,
            (std::vector<Vec2>{Vec2(1, 0), Vec2(1, 1), Vec2(0, 1), Vec2(0, 0)}));
  EXPECT_EQ(w2.source(), "");
  EXPECT_FALSE(w2.occupied_fraction().has_value());
}

TEST(WorldJson, Errors) {
  auto err = [](const std::string& t) {
    return expect_error([&] { parse_world_json(t, "w.json"); });
  };
  const std::string head =
      "{\"schema\": 1, \"dim\": 2,\n\"bounds\": {\"min\": [0, 0], \"max\": [4, 4]},\n";
  InputError e = err("{\"schema\": 1,\n  \"dim\": 2,, }");
  EXPECT_EQ(e.line, 2);
  EXPECT_EQ(e.col, 12);
  EXPECT_NE(e.message.find("invalid JSON"), std::string::npos);
  e = err("[1, 2]");
  EXPECT_NE(e.message.find("object"), std::string::npos);
  e = err("{\"schema\": 2, \"dim\": 2}");
  EXPECT_EQ(e.col, 12);
  EXPECT_NE(e.message.find("schema 1"), std::string::npos);
  e = err("{\"schema\": 1,\n\"dim\": 4}");
  EXPECT_EQ(e.line, 2);
  EXPECT_EQ(e.col, 8);
  e = err("{\"schema\": 1, \"dim\": 2}");
  EXPECT_NE(e.message.find("'bounds'"), std::string::npos);
  e = err(head + "\"obstacles\": [],\n\"colour\": 3}");
  EXPECT_EQ(e.line, 4);
  EXPECT_EQ(e.col, 11);
  EXPECT_NE(e.message.find("unknown key 'colour'"), std::string::npos);
  e = err(head + "\"obstacles\": [\n{\"polygon\": [[0, 0], [1, 1]]}\n]}");
  EXPECT_EQ(e.line, 4);
  EXPECT_EQ(e.col, 13);
  EXPECT_NE(e.message.find("obstacles[0].polygon"), std::string::npos);
  EXPECT_NE(e.message.find("3 distinct"), std::string::npos);
  e = err(head + "\"obstacles\": [{\"polygon\": [[0, 0], [1, 1], [2, 2]]}]}");
  EXPECT_NE(e.message.find("collinear"), std::string::npos);
  e = err(head + "\"obstacles\": [{\"polygon\": [[0, 0], [1, 0, 5], [2, 2]]}]}");
  EXPECT_EQ(e.line, 3);
  EXPECT_EQ(e.col, 36);
  e = err(head + "\"obstacles\": [{\"polygon\": [[0, 0], [1, \"a\"], [2, 2]]}]}");
  EXPECT_EQ(e.col, 40);
  EXPECT_NE(e.message.find("obstacles[0].polygon[1][1]: expected a number"), std::string::npos);
  e = err(head +
          "\"obstacles\": [{\"polygon\": [[0, 0], [1, 0], [1, 1]], \"holes\": [[[0.2, 0.1], [0.2, "
          "0.1]]]}]}");
  EXPECT_NE(e.message.find("obstacles[0].holes[0]"), std::string::npos);
  e = err(head + "\"obstacles\": [], \"occupied_fraction\": 1.5}");
  EXPECT_NE(e.message.find("fraction"), std::string::npos);
  e =
      err("{\"schema\": 1, \"dim\": 2, \"bounds\": {\"min\": [4, 0], \"max\": [4, 4]}, "
          "\"obstacles\": []}");
  EXPECT_EQ(e.col, 35);
  EXPECT_NE(e.message.find("min < max"), std::string::npos);
  e =
      err("{\"schema\": 1, \"dim\": 2, \"bounds\": {\"min\": [0, 0], \"max\": [4, 4]}, "
          "\"obstacles\": [], \"source\": 7}");
  EXPECT_NE(e.message.find("source: expected a string"), std::string::npos);
  e =
      err("{\"schema\": 1, \"dim\": 3, \"bounds\": {\"min\": [0, 0, 0], \"max\": [4, 4, 4]},\n"
          "\"triangles\": [[[0, 0, 0], [1, 0, 0], [2, 0, 0]]]}");
  EXPECT_EQ(e.line, 2);
  EXPECT_EQ(e.col, 15);
  EXPECT_NE(e.message.find("zero area"), std::string::npos);
  e =
      err("{\"schema\": 1, \"dim\": 3, \"bounds\": {\"min\": [0, 0, 0], \"max\": [4, 4, 4]},\n"
          "\"triangles\": [[[0, 0, 0], [1, 0, 0]]]}");
  EXPECT_NE(e.message.find("expected a triangle"), std::string::npos);
  e =
      err("{\"schema\": 1, \"dim\": 3, \"bounds\": {\"min\": [0, 0, 0], \"max\": [4, 4, 4]},\n"
          "\"obstacles\": []}");
  EXPECT_NE(e.message.find("unknown key 'obstacles'"), std::string::npos);
  e = expect_error([] { read_world_json("/nonexistent/dir/w.json"); });
  EXPECT_EQ(e.file, "/nonexistent/dir/w.json");
  e = expect_error([] {
    write_world_json("/nonexistent/dir/w.json", World2::create({Vec2(0, 0), Vec2(1, 1)}, {}, ""));
  });
  EXPECT_NE(e.message.find("cannot write"), std::string::npos);
}

}  // namespace
}  // namespace ripsnav

// Found by fuzz_world_json: nlohmann throws out_of_range (not parse_error) for a number literal
// that overflows a double; it must still be one InputError.
TEST(WorldJsonFuzzRegression, OverflowingNumberIsAnInputError) {
  const std::string text = R"({"schema":1,"dim":2,"bounds":{"min":[0,0],"max":[1e99999,1]},"obstacles":[],"source":""})";
  EXPECT_THROW(ripsnav::parse_world_json(text, "w.json"), ripsnav::InputError);
}
