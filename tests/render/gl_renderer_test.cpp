// Pixel assertions on known scenes, at positions computed with the camera.
#include "render/gl_renderer.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "render/png_writer.hpp"
#include "render/scene_builder.hpp"
#include "render/sequence.hpp"
#include "tests/render/fixture.hpp"

namespace ripsnav::render {
namespace {

using testing::fixture_dir;

Rgb8 rgb(const Color& c) { return {c.r, c.g, c.b}; }

::testing::AssertionResult pixel_is(const Image& img, const Camera& cam, const P3& world,
                                    const Color& want) {
  const auto p = cam.project(world);
  const int x = int(std::floor(p[0])), y = int(std::floor(p[1]));
  if (x < 0 || y < 0 || x >= img.width || y >= img.height) {
    return ::testing::AssertionFailure() << "point projects outside the image";
  }
  const Rgb8 got = img.at(x, y), w = rgb(want);
  if (got == w) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure()
         << "pixel (" << x << "," << y << ") of world (" << world[0] << "," << world[1] << ","
         << world[2] << ") is " << int(got.r) << "," << int(got.g) << "," << int(got.b)
         << ", expected " << int(w.r) << "," << int(w.g) << "," << int(w.b);
}

// One renderer for the whole suite: creating contexts is the slow part.
class GlRendererTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    RenderDef def;
    def.width = 400;
    def.height = 300;
    renderer_ = new GlRenderer(def);
    run2_ = new RunData(read_run(fixture_dir("render_fixture_2d").string()));
    run3_ = new RunData(read_run(fixture_dir("render_fixture_3d").string()));
  }
  static void TearDownTestSuite() {
    delete renderer_;
    delete run2_;
    delete run3_;
  }
  static Camera world_camera(const Scene& s, int w = 400, int h = 300) {
    return ortho_camera(fit_rect(s, Fit::World), w, h);
  }
  static GlRenderer* renderer_;
  static RunData* run2_;
  static RunData* run3_;
  const Palette pal_;
};
GlRenderer* GlRendererTest::renderer_ = nullptr;
RunData* GlRendererTest::run2_ = nullptr;
RunData* GlRendererTest::run3_ = nullptr;

TEST_F(GlRendererTest, ImageHasTheRequestedSize) {
  const Scene s = build_scene(*run2_, 0);
  const Image img = renderer_->render(s, world_camera(s));
  EXPECT_EQ(img.width, 400);
  EXPECT_EQ(img.height, 300);
  EXPECT_EQ(img.rgb.size(), 400u * 300u * 3u);
}

TEST_F(GlRendererTest, Frame2dPixels) {
  const Scene s = build_scene(*run2_, 0);
  const Camera cam = world_camera(s);
  const Image img = renderer_->render(s, cam);
  // Robot bodies in their role colours (frame 0: tail 1, on path 3, head 5).
  EXPECT_TRUE(pixel_is(img, cam, {4, 4, 0}, pal_.robot[size_t(RobotRole::Idle)]));
  EXPECT_TRUE(pixel_is(img, cam, {8, 4, 0}, pal_.robot[size_t(RobotRole::Tail)]));
  EXPECT_TRUE(pixel_is(img, cam, {10, 7, 0}, pal_.robot[size_t(RobotRole::OnPath)]));
  EXPECT_TRUE(pixel_is(img, cam, {14, 5, 0}, pal_.robot[size_t(RobotRole::Head)]));
  EXPECT_TRUE(pixel_is(img, cam, {12, 10, 0}, pal_.robot[size_t(RobotRole::Idle)]));
  // Obstacle interiors; the hole of the square is free space (non-zero winding fill).
  EXPECT_TRUE(pixel_is(img, cam, {25, 5, 0}, pal_.obstacle));
  EXPECT_TRUE(pixel_is(img, cam, {33, 13, 0}, pal_.obstacle));
  EXPECT_TRUE(pixel_is(img, cam, {10, 22, 0}, pal_.obstacle));
  EXPECT_TRUE(pixel_is(img, cam, {29, 9, 0}, pal_.background));
  // Background elsewhere, also outside the world's bounds.
  EXPECT_TRUE(pixel_is(img, cam, {20, 18, 0}, pal_.background));
  EXPECT_TRUE(pixel_is(img, cam, {38, 2, 0}, pal_.background));
  EXPECT_TRUE(pixel_is(img, cam, {-0.5, 15, 0}, pal_.background));
  // The frontier node of row 1.
  EXPECT_TRUE(pixel_is(img, cam, {17, 7, 0}, pal_.frontier));
  // Goal region: its translucent fill over the background.
  const auto g = cam.project({36, 25, 0});
  const Rgb8 got = img.at(int(g[0]), int(g[1]));
  const double a = pal_.goal_fill.a / 255.0;
  EXPECT_NEAR(got.g, pal_.goal_fill.g * a + pal_.background.g * (1 - a), 1.0);
  EXPECT_NEAR(got.r, pal_.goal_fill.r * a + pal_.background.r * (1 - a), 1.0);
}

TEST_F(GlRendererTest, FailedRobotIsCrossed) {
  const Scene s = build_scene(*run2_, 2);
  const Camera cam = world_camera(s);
  const Image img = renderer_->render(s, cam);
  EXPECT_TRUE(pixel_is(img, cam, {10, 7, 0}, pal_.robot_outline));  // centre of the X
  // Frame 2 has no plan: everybody else idle, no frontier marker at (15, 13)'s old target.
  EXPECT_TRUE(pixel_is(img, cam, {17, 7, 0}, pal_.robot[size_t(RobotRole::Idle)]));
}

TEST_F(GlRendererTest, EdgesAreDrawnBetweenRobots) {
  SceneDef def;
  def.simplices = false;
  def.fences = false;
  const Scene s = build_scene(*run2_, 0, def);
  const Camera cam = world_camera(s);
  const Image img = renderer_->render(s, cam);
  // Midpoint of the sensing edge 0-1 ((4,4)-(8,4)): not background any more.
  const auto p = cam.project({6, 4, 0});
  EXPECT_NE(img.at(int(p[0]), int(p[1])), rgb(pal_.background));
  def.edges = false;
  const Scene bare = build_scene(*run2_, 0, def);
  EXPECT_TRUE(pixel_is(renderer_->render(bare, cam), cam, {6, 4, 0}, pal_.background));
}

TEST_F(GlRendererTest, OverlayTextIsDrawnTopLeft) {
  SceneDef def;
  const Scene with = build_scene(*run2_, 0, def);
  def.text = false;
  const Scene without = build_scene(*run2_, 0, def);
  const Camera cam = world_camera(with);
  const Image a = renderer_->render(with, cam), b = renderer_->render(without, cam);
  auto dark = [](const Rgb8& p) { return p.r < 90 && p.g < 90 && p.b < 90; };
  int new_dark = 0, differ_below = 0;
  for (int y = 0; y < a.height; ++y) {
    for (int x = 0; x < a.width; ++x) {
      const Rgb8 p = a.at(x, y);
      if (y < 50 && dark(p) && !dark(b.at(x, y))) ++new_dark;
      if (y >= 60 && !(p == b.at(x, y))) ++differ_below;
    }
  }
  EXPECT_GT(new_dark, 100);    // glyph pixels
  EXPECT_EQ(differ_below, 0);  // and nothing else changes
}

TEST_F(GlRendererTest, SameInputGivesIdenticalBytes) {
  const Scene s = build_scene(*run2_, 0);
  const Camera cam = world_camera(s);
  const auto a = encode_png(renderer_->render(s, cam));
  const auto b = encode_png(renderer_->render(s, cam));
  EXPECT_EQ(a, b);
  // A second context gives the same pixels.
  RenderDef def;
  def.width = 400;
  def.height = 300;
  GlRenderer other(def);
  const auto c = encode_png(other.render(s, cam));
  renderer_->make_current();
  EXPECT_EQ(a, c);
}

TEST_F(GlRendererTest, SupersamplingKeepsFlatColours) {
  RenderDef def;
  def.width = 200;
  def.height = 150;
  def.supersample = 3;
  GlRenderer ss(def);
  const Scene s = build_scene(*run2_, 0);
  const Camera cam = world_camera(s, 200, 150);
  const Image img = ss.render(s, cam);
  renderer_->make_current();
  EXPECT_EQ(img.width, 200);
  EXPECT_TRUE(pixel_is(img, cam, {14, 5, 0}, pal_.robot[size_t(RobotRole::Head)]));
  EXPECT_TRUE(pixel_is(img, cam, {25, 5, 0}, pal_.obstacle));
  EXPECT_TRUE(pixel_is(img, cam, {29, 9, 0}, pal_.background));
}

TEST_F(GlRendererTest, TeamFitAndViewport) {
  const Scene s = build_scene(*run2_, 0);
  // Team box (4..14, 4..10) grown by R = 6: the obstacle at x >= 24 is outside the view.
  const Camera team = ortho_camera(fit_rect(s, Fit::Team), 400, 300);
  const auto p = team.project({25, 5, 0});
  EXPECT_GE(p[0], 400.0);
  const Image img = renderer_->render(s, team);
  EXPECT_TRUE(pixel_is(img, team, {14, 5, 0}, pal_.robot[size_t(RobotRole::Head)]));
  // A user viewport zoomed onto the square obstacle.
  const Camera zoom = ortho_camera({23, 3, 35, 15}, 400, 300);
  const Image z = renderer_->render(s, zoom);
  EXPECT_TRUE(pixel_is(z, zoom, {25, 5, 0}, pal_.obstacle));
  EXPECT_TRUE(pixel_is(z, zoom, {29, 9, 0}, pal_.background));
  EXPECT_TRUE(pixel_is(z, zoom, {23.5, 9, 0}, pal_.background));
}

TEST_F(GlRendererTest, ThreeDViewsDifferBetweenCameraPoses) {
  const Scene s = build_scene(*run3_, 0);
  Orbit o;
  const Camera a = orbit_camera(s, o, 400, 300);
  o.azimuth_deg += 90;
  const Camera b = orbit_camera(s, o, 400, 300);
  const Image ia = renderer_->render(s, a), ib = renderer_->render(s, b);
  int differ = 0;
  for (std::size_t i = 0; i < ia.rgb.size(); ++i) differ += ia.rgb[i] != ib.rgb[i];
  EXPECT_GT(differ, 5000);
  // The spheres and the obstacle box are drawn where the camera puts them.
  for (const Camera* cam : {&a, &b}) {
    const Image& img = cam == &a ? ia : ib;
    for (const P3& c : {P3{3, 3, 2}, P3{6, 3, 2}, P3{12, 10, 3}}) {
      const auto p = cam->project(c);
      EXPECT_NE(img.at(int(p[0]), int(p[1])), rgb(pal_.background));
    }
  }
  // Robot 0 is idle: its sphere's centre is a shade of the idle colour (blue dominates).
  const auto p = a.project({3, 3, 2});
  const Rgb8 c = ia.at(int(p[0]), int(p[1]));
  EXPECT_GT(c.b, c.r);
  EXPECT_GT(c.b, c.g);
  // Frontier marker drawn on top.
  EXPECT_TRUE(pixel_is(ia, a, {8, 9, 7}, pal_.frontier));
}

TEST_F(GlRendererTest, ThreeDSceneSeenFromAbove) {
  const Scene s = build_scene(*run3_, 0);
  const Camera cam = frame_camera(s, CameraDef{}, false, 0, 400, 300);
  EXPECT_FALSE(cam.perspective);
  const Image img = renderer_->render(s, cam);
  // Top face of the box (z = 6) seen straight down: a lit shade, not the background.
  const auto p = cam.project({12, 10, 6});
  EXPECT_NE(img.at(int(p[0]), int(p[1])), rgb(pal_.background));
  EXPECT_TRUE(pixel_is(img, cam, {18, 3, 0}, pal_.background));
}

// The renderer keeps the mesh it uploaded while the scene's triangles stay the same: a scene with
// another mesh (here: the box moved by 4 along y, then none) draws that mesh, the same bytes as a
// fresh renderer, and going back gives the first bytes again.
TEST_F(GlRendererTest, KeptMeshFollowsTheScenesTriangles) {
  const Scene s = build_scene(*run3_, 0);
  ASSERT_FALSE(s.obstacle_triangles.empty());
  Scene moved = s, none = s;
  for (Triangle& t : moved.obstacle_triangles)
    for (P3& v : t.v) v[1] += 4;
  none.obstacle_triangles.clear();
  const Camera cam = orbit_camera(s, Orbit{}, 400, 300);
  const auto a = encode_png(renderer_->render(s, cam));
  const auto b = encode_png(renderer_->render(moved, cam));
  const auto c = encode_png(renderer_->render(none, cam));
  const auto a2 = encode_png(renderer_->render(s, cam));
  RenderDef def;
  def.width = 400;
  def.height = 300;
  GlRenderer fresh(def);
  const auto b_fresh = encode_png(fresh.render(moved, cam));
  const auto c_fresh = encode_png(fresh.render(none, cam));
  renderer_->make_current();
  EXPECT_NE(a, b);
  EXPECT_NE(a, c);
  EXPECT_EQ(b, b_fresh);
  EXPECT_EQ(c, c_fresh);
  EXPECT_EQ(a, a2);
}

TEST(GlRenderer, RejectsBadSizes) {
  RenderDef def;
  def.width = 0;
  EXPECT_THROW(GlRenderer{def}, std::invalid_argument);
  def.width = 10;
  def.supersample = 5;
  EXPECT_THROW(GlRenderer{def}, std::invalid_argument);
}

TEST(GlRenderer, MissingFontIsAClearError) {
  RenderDef def;
  def.width = def.height = 32;
  def.font_path = "/nonexistent/font.ttf";
  try {
    GlRenderer r(def);
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("fonts-dejavu-core"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace ripsnav::render
