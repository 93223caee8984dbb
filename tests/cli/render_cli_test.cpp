// ripsnav render, end to end through the built executable.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "../render/timed_run.hpp"
#include "cli_runner.hpp"

namespace {

namespace fs = std::filesystem;

struct Result {
  int code = -1;
  std::string out, err;
};

std::string read_all(const fs::path& p) { return ripsnav::test::slurp(p); }

// "a b  c" -> {"a", "b", "c"} (the tests' arguments hold no spaces).
std::vector<std::string> words(const std::string& s) {
  std::istringstream in(s);
  std::vector<std::string> out;
  for (std::string w; in >> w;) out.push_back(w);
  return out;
}

class RenderCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = ripsnav::test::scratch_dir("ripsnav_render_cli");
    run_ = dir_ / "run";
    fs::copy(fs::path(RIPSNAV_TEST_DATA) / "render_fixture_2d", run_, fs::copy_options::recursive);
  }
  void TearDown() override {
    std::error_code ec;
    if (!HasFailure()) fs::remove_all(dir_, ec);
  }

  // Runs `ripsnav render ARGS` (split at spaces) with optional environment entries (e.g.
  // "PATH=/x", replacing the inherited PATH).
  Result render(const std::string& args, const std::vector<std::string>& env = {}) const {
    std::vector<std::string> all = words(args);
    all.insert(all.begin(), "render");
    const ripsnav::test::CliResult r = ripsnav::test::run_cli(dir_, all, env);
    return {r.exit_code, r.out, r.err};
  }

  static int png_width(const fs::path& p) {
    const std::string b = read_all(p);
    if (b.size() < 24) return -1;
    return (static_cast<unsigned char>(b[18]) << 8) | static_cast<unsigned char>(b[19]);
  }
  static int png_height(const fs::path& p) {
    const std::string b = read_all(p);
    if (b.size() < 24) return -1;
    return (static_cast<unsigned char>(b[22]) << 8) | static_cast<unsigned char>(b[23]);
  }
  // An executable ffmpeg on PATH (what `command -v ffmpeg` finds).
  static bool has_ffmpeg() {
    const char* path = std::getenv("PATH");
    std::istringstream dirs(path ? path : "");
    for (std::string d; std::getline(dirs, d, ':');)
      if (!d.empty() && ::access((fs::path(d) / "ffmpeg").c_str(), X_OK) == 0) return true;
    return false;
  }

  fs::path dir_, run_;
};

int count_lines(const std::string& s) { return int(std::count(s.begin(), s.end(), '\n')); }

TEST_F(RenderCli, WritesFramesAndSaysWhere) {
  const Result r = render(run_.string() + " --size 320x240");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("frames: " + (run_ / "frames").string()), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("3 frames, steps 0..2"), std::string::npos) << r.out;
  EXPECT_TRUE(r.err.empty()) << r.err;
  for (const char* name : {"frame_000000.png", "frame_000001.png", "frame_000002.png"}) {
    EXPECT_EQ(png_width(run_ / "frames" / name), 320) << name;
    EXPECT_EQ(png_height(run_ / "frames" / name), 240) << name;
  }
  EXPECT_FALSE(fs::exists(run_ / "frames" / "frame_000003.png"));
}

// The hand-built one-step run (tests/render/timed_run.hpp): 3 s of schedule.
TEST_F(RenderCli, FpsSamplesTheScheduleInTime) {
  const fs::path timed = dir_ / "timed";
  ripsnav::render::testing::write_timed_run(timed);
  const Result r = render(timed.string() + " --size 320x240 --fps 2");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("frame_000006.png (7 frames, steps 0..1 at 2 fps over 3.00 s of schedule, "
                       "320x240, "),
            std::string::npos)
      << r.out;
  EXPECT_TRUE(fs::exists(timed / "frames" / "frame_000006.png"));
  EXPECT_FALSE(fs::exists(timed / "frames" / "frame_000007.png"));
  // A fractional rate: t 0, 0.8, 1.6, 2.4, then 3.
  const Result f =
      render(timed.string() + " --size 64x48 --fps 1.25 --out " + (dir_ / "slow").string());
  ASSERT_EQ(f.code, 0) << f.err;
  EXPECT_NE(f.out.find("(5 frames, steps 0..1 at 1.25 fps over 3.00 s"), std::string::npos)
      << f.out;
  // Without --fps: one frame per step, as before.
  const Result d = render(timed.string() + " --size 320x240 --out " + (dir_ / "steps").string());
  ASSERT_EQ(d.code, 0) << d.err;
  EXPECT_NE(d.out.find("frame_000001.png (2 frames, steps 0..1 every 1, 320x240, "),
            std::string::npos)
      << d.out;
  EXPECT_FALSE(fs::exists(dir_ / "steps" / "frame_000002.png"));
  // The first sampled frame is the step frame plus the time in the text, so they differ.
  EXPECT_TRUE(read_all(timed / "frames" / "frame_000000.png") !=
              read_all(dir_ / "steps" / "frame_000000.png"));
}

TEST_F(RenderCli, SameInputSameBytes) {
  ASSERT_EQ(render(run_.string() + " --size 200x150 --out " + (dir_ / "a").string()).code, 0);
  ASSERT_EQ(render(run_.string() + " --size 200x150 --out " + (dir_ / "b").string()).code, 0);
  for (const char* name : {"frame_000000.png", "frame_000001.png", "frame_000002.png"}) {
    EXPECT_EQ(read_all(dir_ / "a" / name), read_all(dir_ / "b" / name)) << name;
  }
}

TEST_F(RenderCli, OptionsSelectStepsAndViews) {
  const Result r = render(run_.string() +
                          " --size 100x80 --from 1 --every 1 --to 2 --view 3d --camera 30,40 "
                          "--orbit 5 --show edges,path --aa 1 --zlevel 6 --out " +
                          (dir_ / "o").string());
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("2 frames, steps 1..2"), std::string::npos) << r.out;
  EXPECT_EQ(png_width(dir_ / "o" / "frame_000001.png"), 100);
  const Result v = render(run_.string() + " --size 100x80 --fit team --viewport 0,0,20,20 --out " +
                          (dir_ / "v").string());
  EXPECT_EQ(v.code, 0) << v.err;
}

TEST_F(RenderCli, MissingFileExits2WithoutFrames) {
  fs::remove(run_ / "steps.csv");
  const Result r = render(run_.string());
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(r.out.empty()) << r.out;
  EXPECT_EQ(count_lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find((run_ / "steps.csv").string() + ": missing file"), std::string::npos)
      << r.err;
  EXPECT_FALSE(fs::exists(run_ / "frames"));
}

TEST_F(RenderCli, CorruptFileNamesFileAndLine) {
  std::string t = read_all(run_ / "trajectory.csv");
  t.replace(t.find("1,3,14,5,active"), 15, "1,3,14,?,active");
  std::ofstream(run_ / "trajectory.csv", std::ios::binary) << t;
  const Result r = render(run_.string());
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(count_lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find((run_ / "trajectory.csv").string() + ":11: expected a finite number for y"),
            std::string::npos)
      << r.err;
  EXPECT_FALSE(fs::exists(run_ / "frames"));
}

TEST_F(RenderCli, NotARunFolder) {
  const Result r = render((dir_ / "nothing").string());
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("expected a run folder"), std::string::npos) << r.err;
}

TEST_F(RenderCli, BadOptionsExit2) {
  const std::pair<const char*, const char*> cases[] = {
      {"--size 10", "--size"},
      {"--size 0x100", "--size"},
      {"--every 0", "--every"},
      {"--from -1", "--from"},
      {"--from 2 --to 1", "--to"},
      {"--view 4d", "--view"},
      {"--show edges,foo", "--show"},
      {"--camera 1", "--camera"},
      {"--fit all", "--fit"},
      {"--viewport 1,1,0,2", "--viewport"},
      {"--zlevel 10", "--zlevel"},
      {"--aa 9", "--aa"},
      {"--video out.avi", "--video"},
      {"--fps 0", "--fps"},
      {"--fps -1", "--fps"},
      {"--fps abc", "--fps"},
      {"--fps inf", "--fps"},
      {"--fps nan", "--fps"},
      {"--fps 2 --every 2", "--every"},
      {"--fps 100 --max-frames 10", "--fps"},  // 301 frames
      {"--fps 2 --max-frames 0", "--max-frames"},
      {"--max-frames 5", "--max-frames"},  // only with --fps
      {"--video-fps 0", "--video-fps"},
      {"--from 7", "--from"},
  };
  for (const auto& [args, opt] : cases) {
    const Result r = render(run_.string() + " " + args);
    EXPECT_EQ(r.code, 2) << args;
    EXPECT_EQ(r.err.rfind(opt, 0), 0u) << args << ": " << r.err;
    EXPECT_EQ(count_lines(r.err), 1) << args << ": " << r.err;
  }
  EXPECT_FALSE(fs::exists(run_ / "frames"));
}

TEST_F(RenderCli, MissingFfmpegKeepsFramesAndExplains) {
  // An empty PATH hides ffmpeg whether or not it is installed.
  fs::create_directories(dir_ / "empty_path");
  const Result r = render(run_.string() + " --size 64x48 --video " + (dir_ / "m.mp4").string(),
                          {"PATH=" + (dir_ / "empty_path").string()});
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("Debian package ffmpeg"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("ffmpeg -nostdin"), std::string::npos) << r.err;
  EXPECT_NE(r.out.find("frames: "), std::string::npos);
  EXPECT_EQ(r.out.find("video: "), std::string::npos);
  EXPECT_TRUE(fs::exists(run_ / "frames" / "frame_000002.png"));
  EXPECT_FALSE(fs::exists(dir_ / "m.mp4"));
}

TEST_F(RenderCli, WritesMp4AndGif) {
  if (!has_ffmpeg()) GTEST_SKIP() << "ffmpeg is not installed (Debian package ffmpeg)";
  // Odd sizes are made even by the scale filter.
  const Result r = render(run_.string() + " --size 101x75 --video " + (dir_ / "m.mp4").string());
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("video: " + (dir_ / "m.mp4").string()), std::string::npos) << r.out;
  ASSERT_TRUE(fs::exists(dir_ / "m.mp4"));
  EXPECT_GT(fs::file_size(dir_ / "m.mp4"), 100u);
  EXPECT_EQ(read_all(dir_ / "m.mp4").substr(4, 4), "ftyp");
  const Result g = render(run_.string() + " --size 80x60 --fps 4 --video-fps 8 --video " +
                          (dir_ / "m.gif").string());
  ASSERT_EQ(g.code, 0) << g.err;
  EXPECT_NE(g.out.find("13 frames"), std::string::npos) << g.out;  // 3 s at 4 fps
  EXPECT_EQ(read_all(dir_ / "m.gif").substr(0, 3), "GIF");
}

}  // namespace
