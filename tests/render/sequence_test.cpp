#include "render/sequence.hpp"

#include <gtest/gtest.h>
#include <omp.h>

#include <filesystem>

#include "maps/input_error.hpp"
#include "tests/render/fixture.hpp"

namespace ripsnav::render {
namespace {

namespace fs = std::filesystem;
using testing::scratch_copy;
using testing::slurp;

std::vector<std::string> listing(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

SequenceDef small(const fs::path& run) {
  SequenceDef d;
  d.run_dir = run.string();
  d.render.width = 160;
  d.render.height = 120;
  return d;
}

TEST(Sequence, WritesOneFramePerStep) {
  const auto run = scratch_copy("render_fixture_2d");
  const SequenceResult r = render_sequence(small(run));
  EXPECT_EQ(r.out_dir, (run / "frames").string());
  EXPECT_EQ(r.frames, 3);
  EXPECT_EQ(r.first_step, 0);
  EXPECT_EQ(r.last_step, 2);
  EXPECT_EQ(listing(run / "frames"),
            (std::vector<std::string>{"frame_000000.png", "frame_000001.png", "frame_000002.png"}));
  for (const auto& name : listing(run / "frames")) {
    const Image img = read_png((run / "frames" / name).string());
    EXPECT_EQ(img.width, 160);
    EXPECT_EQ(img.height, 120);
  }
  // No temporary folder is left beside the output.
  for (const auto& name : listing(run)) EXPECT_EQ(name.find(".partial"), std::string::npos) << name;
}

TEST(Sequence, BytesDoNotDependOnTheThreadCount) {
  const auto run = scratch_copy("render_fixture_2d");
  SequenceDef d = small(run);
  d.batch = 2;
  const int saved = omp_get_max_threads();
  omp_set_num_threads(1);
  d.out_dir = (run / "one").string();
  render_sequence(d);
  omp_set_num_threads(2);
  d.out_dir = (run / "two").string();
  render_sequence(d);
  omp_set_num_threads(saved);
  for (const auto& name : listing(run / "one")) {
    EXPECT_EQ(slurp(run / "one" / name), slurp(run / "two" / name)) << name;
  }
  EXPECT_EQ(listing(run / "one"), listing(run / "two"));
  // Different frames differ.
  EXPECT_NE(slurp(run / "one" / "frame_000000.png"), slurp(run / "one" / "frame_000001.png"));
}

TEST(Sequence, StepSelectionNumbersFramesInOrder) {
  const auto run = scratch_copy("render_fixture_2d");
  SequenceDef d = small(run);
  d.steps.every = 2;
  const SequenceResult r = render_sequence(d);
  EXPECT_EQ(r.frames, 2);
  EXPECT_EQ(r.last_step, 2);
  EXPECT_EQ(listing(run / "frames"),
            (std::vector<std::string>{"frame_000000.png", "frame_000001.png"}));
}

TEST(Sequence, ReplacesOldFramesAndKeepsOtherFiles) {
  const auto run = scratch_copy("render_fixture_2d");
  SequenceDef d = small(run);
  render_sequence(d);
  testing::write_text(run / "frames" / "notes.txt", "keep me");
  d.steps.to = 0;
  render_sequence(d);
  EXPECT_EQ(listing(run / "frames"), (std::vector<std::string>{"frame_000000.png", "notes.txt"}));
}

TEST(Sequence, OutputFolderWithTrailingSlash) {
  const auto run = scratch_copy("render_fixture_2d");
  SequenceDef d = small(run);
  d.steps.to = 0;
  d.out_dir = (run / "out").string() + "/";
  const SequenceResult r = render_sequence(d);
  EXPECT_EQ(r.out_dir, (run / "out").string());
  EXPECT_EQ(listing(run / "out"), (std::vector<std::string>{"frame_000000.png"}));
  for (const auto& name : listing(run)) EXPECT_EQ(name.find(".partial"), std::string::npos) << name;
}

TEST(Sequence, BrokenRunFolderWritesNothing) {
  const auto run = scratch_copy("render_fixture_2d");
  testing::replace_in(run / "paths.csv", "1,0,1,3,10,7", "1,0,1,3,ten,7");
  EXPECT_THROW(render_sequence(small(run)), InputError);
  EXPECT_FALSE(fs::exists(run / "frames"));
  for (const auto& name : listing(run)) EXPECT_EQ(name.find(".partial"), std::string::npos) << name;
}

TEST(Sequence, RenderFailureRemovesPartialOutput) {
  const auto run = scratch_copy("render_fixture_2d");
  SequenceDef d = small(run);
  d.render.font_path = "/nonexistent/font.ttf";
  try {
    render_sequence(d);
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("no frames written"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(run / "frames"));
  for (const auto& name : listing(run)) EXPECT_EQ(name.find(".partial"), std::string::npos) << name;
}

TEST(Sequence, OrbitTurnsTheCamera) {
  const auto run = scratch_copy("render_fixture_3d");
  SequenceDef d = small(run);
  d.steps.to = 0;
  d.out_dir = (run / "still").string();
  render_sequence(d);
  d.camera.orbit.azimuth_deg += 45;
  d.out_dir = (run / "turned").string();
  render_sequence(d);
  EXPECT_NE(slurp(run / "still" / "frame_000000.png"), slurp(run / "turned" / "frame_000000.png"));
  // --orbit: frame i is turned by i * deg; frame 0 is unchanged.
  d.camera.orbit.azimuth_deg -= 45;
  d.camera.orbit_deg_per_frame = 45;
  d.steps.to.reset();
  d.out_dir = (run / "orbit").string();
  render_sequence(d);
  EXPECT_EQ(slurp(run / "still" / "frame_000000.png"), slurp(run / "orbit" / "frame_000000.png"));
}

TEST(Sequence, FpsSamplesTheSchedule) {
  const auto run = testing::timed_run();
  SequenceDef d = small(run);
  d.fps = 2;  // one step of 3 s: t 0, 0.5, ..., 2.5 and 3
  const SequenceResult r = render_sequence(d);
  EXPECT_EQ(r.frames, 7);
  EXPECT_EQ(r.first_step, 0);
  EXPECT_EQ(r.last_step, 1);
  EXPECT_EQ(r.schedule_s, 3);
  const auto names = listing(run / "frames");
  ASSERT_EQ(names.size(), 7u);
  EXPECT_EQ(names.back(), "frame_000006.png");
  // Robots move between the frames.
  EXPECT_NE(slurp(run / "frames" / "frame_000002.png"), slurp(run / "frames" / "frame_000003.png"));
}

TEST(Sequence, SampledFramesAtStepEndsEqualTheStepFrames) {
  // Two steps of 1.5 s at 2 fps: frames 0, 3 and 6 fall on the ends of steps 0, 1 and 2. Without
  // the text (which adds the time) they are the same pictures as the step frames.
  const auto run = scratch_copy("render_fixture_2d");
  SequenceDef d = small(run);
  d.scene.text = false;
  d.out_dir = (run / "steps").string();
  ASSERT_EQ(render_sequence(d).frames, 3);
  d.fps = 2;
  d.out_dir = (run / "timed").string();
  ASSERT_EQ(render_sequence(d).frames, 7);
  const std::pair<const char*, const char*> same[] = {{"frame_000000.png", "frame_000000.png"},
                                                      {"frame_000001.png", "frame_000003.png"},
                                                      {"frame_000002.png", "frame_000006.png"}};
  for (const auto& [step, timed] : same)
    EXPECT_EQ(slurp(run / "steps" / step), slurp(run / "timed" / timed)) << step << " " << timed;
  EXPECT_NE(slurp(run / "timed" / "frame_000000.png"), slurp(run / "timed" / "frame_000001.png"));
}

TEST(Sequence, FpsRefusesEveryAndTooManyFramesBeforeWriting) {
  const auto run = testing::timed_run();
  SequenceDef d = small(run);
  d.fps = 2;
  d.steps.every = 2;
  try {
    render_sequence(d);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file, "--every");
  }
  d.steps.every = 1;
  d.max_frames = 6;  // 7 needed
  try {
    render_sequence(d);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file, "--fps");
    EXPECT_NE(e.message.find("more than --max-frames 6"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(run / "frames"));
  for (const auto& name : listing(run))
    EXPECT_EQ(name.find(".partial"), std::string::npos) << name;
}

TEST(Sequence, FrameCameraFollowsTheView) {
  const RunData run = read_run(testing::fixture_dir("render_fixture_2d").string());
  const Scene s = build_scene(run, 0);
  CameraDef def;
  EXPECT_FALSE(frame_camera(s, def, false, 0, 100, 100).perspective);
  EXPECT_TRUE(frame_camera(s, def, true, 0, 100, 100).perspective);
  def.viewport = Rect2{0, 0, 10, 10};
  const Camera c = frame_camera(s, def, false, 0, 100, 100);
  const auto p = c.project({5, 5, 0});
  EXPECT_DOUBLE_EQ(p[0], 50);
  EXPECT_DOUBLE_EQ(p[1], 50);
  const auto q = c.project({0, 10, 0});  // top left corner
  EXPECT_NEAR(q[0], 0, 1e-9);
  EXPECT_NEAR(q[1], 0, 1e-9);
}

}  // namespace
}  // namespace ripsnav::render
