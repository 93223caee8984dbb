#include "maps/named_world.hpp"

#include <gtest/gtest.h>

#include <string>
#include <variant>

namespace ripsnav {
namespace {

const std::string kMovingAi = std::string(RIPSNAV_TEST_DATA) + "/movingai/random-32-32-10.map";

template <class F>
InputError error_of(F&& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e;
  }
  ADD_FAILURE() << "no InputError";
  return InputError("", "");
}

TEST(NamedWorld, BuiltinAndFile) {
  const ScenarioWorld b = load_named_world("thesis-free");
  ASSERT_TRUE(std::holds_alternative<World2>(b.world));
  EXPECT_EQ(std::get<World2>(b.world).bounds().min, Vec2(-30, -30));
  EXPECT_EQ(std::get<World2>(b.world).bounds().max, Vec2(180, 280));
  const ScenarioWorld f = load_named_world(kMovingAi);
  EXPECT_EQ(std::get<World2>(f.world).bounds().max, Vec2(32, 32));
  EXPECT_TRUE(std::holds_alternative<World3>(load_named_world("3d-window").world));
}

TEST(NamedWorld, ErrorsNameTheLabels) {
  NamedWorldDef def;
  def.seed = 3;
  InputError e = error_of([&] { load_named_world(kMovingAi, def); });
  EXPECT_EQ(e.file, "--map-seed");
  EXPECT_EQ(e.message, "only built-in maps have a seed; '" + kMovingAi + "' is a map file");
  def = {};
  def.dim = 3;
  def.wanted_by = "pts.csv";
  e = error_of([&] { load_named_world("thesis-free", def); });
  EXPECT_EQ(std::string(e.what()), "--map: built-in 'thesis-free' is a 2D map, but pts.csv holds 3D points");
  def = {};
  def.map_label = "load_world";
  e = error_of([&] { load_named_world("nowhere", def); });
  EXPECT_EQ(e.file, "load_world");
  EXPECT_EQ(e.message.rfind("expected a built-in map (", 0), 0u);
}

}  // namespace
}  // namespace ripsnav
