#include "maps/ros_map.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "maps/input_error.hpp"
#include "test_util.hpp"

namespace ripsnav {
namespace {

using test::expect_error;
using test::slurp;

namespace fs = std::filesystem;
const std::string kDir = std::string(RIPSNAV_TEST_DATA) + "/ros/";

// g_valid_image_content from nav2's test_constants.cpp: 100 values, row-major, lower-left first.
std::vector<int> nav2_expected() {
  const std::string text = slurp(kDir + "test_constants.cpp.txt");
  const std::size_t start = text.find('{', text.find("g_valid_image_content[]"));
  const std::size_t end = text.find('}', start);
  std::vector<int> v;
  std::string num;
  for (std::size_t i = start + 1; i <= end; ++i) {
    if (std::isdigit(static_cast<unsigned char>(text[i]))) {
      num += text[i];
    } else if (!num.empty()) {
      v.push_back(std::stoi(num));
      num.clear();
    }
  }
  return v;
}

class TempDir {
 public:
  TempDir() {
    path_ = fs::temp_directory_path() /
            ("ripsnav_ros_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) +
             "_" + ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(path_);
  }
  ~TempDir() { fs::remove_all(path_); }
  std::string write(const std::string& name, const std::string& content) const {
    const std::string p = (path_ / name).string();
    std::ofstream(p, std::ios::binary) << content;
    return p;
  }

 private:
  fs::path path_;
};

std::string yaml_with(const std::string& image, const std::string& extra,
                      const std::string& mode = "trinary", const std::string& negate = "0") {
  return "image: " + image +
         "\nresolution: 0.1\norigin: [2.0, 3.0, 0.0]\noccupied_thresh: 0.65\n"
         "free_thresh: 0.196\nnegate: " +
         negate + "\nmode: " + mode + "\n" + extra;
}

std::vector<int> values(const OccupancyGrid& g) { return {g.data.begin(), g.data.end()}; }

TEST(RosMap, Nav2TestMapTrinaryMatchesTestConstants) {
  const std::vector<int> expected = nav2_expected();
  ASSERT_EQ(expected.size(), 100u);
  RosMapOptions opt;
  opt.image_override = kDir + "testmap.pgm";
  const RosMap m = load_ros_map(kDir + "testmap.yaml", opt);
  EXPECT_EQ(m.grid.width, 10);
  EXPECT_EQ(m.grid.height, 10);
  EXPECT_EQ(values(m.grid), expected);
  EXPECT_EQ(m.meta.image, "testmap.png");
  EXPECT_EQ(m.meta.resolution, 0.1);  // g_valid_image_res
  EXPECT_EQ(m.meta.origin, Vec2(2.0, 3.0));
  EXPECT_EQ(m.meta.yaw, 1.0);
  EXPECT_EQ(m.meta.occupied_thresh, 0.65);
  EXPECT_EQ(m.meta.free_thresh, 0.196);
  EXPECT_FALSE(m.meta.negate);
  EXPECT_EQ(m.meta.mode, RosMapMode::Trinary);
  EXPECT_TRUE(m.warnings.empty());
  EXPECT_EQ(m.grid.at(0, 1), 100);  // second value of the lower-left-first list
}

TEST(RosMap, Nav2TestMapYawIsRefusedNamingTheOriginLine) {
  RosMapOptions opt;
  opt.image_override = kDir + "testmap.pgm";
  const RosMap m = load_ros_map(kDir + "testmap.yaml", opt);
  const InputError e = expect_error([&] { ros_map_to_world(m); });
  EXPECT_EQ(e.file, kDir + "testmap.yaml");
  EXPECT_EQ(e.line, 3);
  EXPECT_NE(e.message.find("yaw"), std::string::npos);
}

TEST(RosMap, Nav2TestMapImageAsWrittenIsMissing) {
  const InputError e = expect_error([] { load_ros_map(kDir + "testmap.yaml"); });
  EXPECT_EQ(e.file, kDir + "testmap.yaml");
  EXPECT_EQ(e.line, 1);
  EXPECT_NE(e.message.find("testmap.png"), std::string::npos);
}

TEST(RosMap, Nav2TestMapScaleRawNegate) {
  const std::vector<int> trinary = nav2_expected();
  const std::string pgm = kDir + "testmap.pgm";
  TempDir dir;
  // The image holds only 0 (occupied: 100) and 254 (free: 0).
  const RosMap scale = load_ros_map(dir.write("s.yaml", yaml_with(pgm, "", "scale")));
  EXPECT_EQ(values(scale.grid), trinary);
  std::vector<int> raw, negated;
  for (int v : trinary) {
    raw.push_back(v == 100 ? 0 : -1);  // round(255 * 0/255) = 0; 254 is > 100: unknown
    negated.push_back(100 - v);
  }
  EXPECT_EQ(values(load_ros_map(dir.write("r.yaml", yaml_with(pgm, "", "raw"))).grid), raw);
  EXPECT_EQ(values(load_ros_map(dir.write("n.yaml", yaml_with(pgm, "", "trinary", "1"))).grid),
            negated);
  EXPECT_EQ(values(load_ros_map(dir.write("b.yaml", yaml_with(pgm, "", "trinary", "true"))).grid),
            negated);

  // With yaw 0 the world is the 1x1 m map at (2, 3).
  const RosWorld w = ros_map_to_world(scale);
  EXPECT_EQ(w.world.bounds().min, Vec2(2, 3));
  EXPECT_EQ(w.world.bounds().max, Vec2(2 + 10 * 0.1, 3 + 10 * 0.1));
  std::int64_t occupied = 0;
  for (int v : trinary) occupied += v == 100;
  EXPECT_EQ(w.blocked_cells, occupied);
  for (int y = 0; y < 10; ++y)
    for (int x = 0; x < 10; ++x) {
      const Vec2 c(2 + (x + 0.5) * 0.1, 3 + (y + 0.5) * 0.1);
      EXPECT_EQ(w.world.locate(c) == PointLocation::Inside, trinary[y * 10 + x] == 100);
    }
}

TEST(RosMap, ModesOnHandPickedShades) {
  TempDir dir;
  // maxval 255: occ = 1 - v/255.
  const std::string pgm =
      dir.write("p.pgm", "P2\n# shades\n8 1\n255\n0 255 128 50 100 101 200 210\n");
  auto decode = [&](const std::string& mode) {
    return values(load_ros_map(dir.write(mode + ".yaml", yaml_with(pgm, "", mode))).grid);
  };
  // 128: occ 0.498 -> (0.498-0.196)/0.454 = 0.665 -> 67; 100: 0.6078 -> 91; 101: 0.6039 -> 90;
  // 200: 0.2157 -> 4; 210: 0.1765 < free_thresh.
  EXPECT_EQ(decode("trinary"), (std::vector<int>{100, 0, -1, 100, -1, -1, -1, 0}));
  EXPECT_EQ(decode("scale"), (std::vector<int>{100, 0, 67, 100, 91, 90, 4, 0}));
  EXPECT_EQ(decode("raw"), (std::vector<int>{0, -1, -1, 50, 100, -1, -1, -1}));
}

TEST(RosMap, ImageRowZeroIsTheTop) {
  TempDir dir;
  const std::string pgm = dir.write("t.pgm", "P2 2 2 255 0 255 255 255");
  const RosMap m = load_ros_map(dir.write("t.yaml", yaml_with(pgm, "")));
  EXPECT_EQ(m.grid.at(0, 1), 100);  // top-left pixel
  EXPECT_EQ(m.grid.at(0, 0), 0);
  EXPECT_EQ(m.grid.at(1, 1), 0);
}

TEST(RosMap, SixteenBitPgm) {
  TempDir dir;
  const std::string bytes =
      std::string("P5\n3 1\n65535\n") + '\x00' + '\x00' + '\xff' + '\xff' + '\x80' + '\x00';
  const std::string pgm = dir.write("w.pgm", bytes);
  const RosMap m = load_ros_map(dir.write("w.yaml", yaml_with(pgm, "")));
  EXPECT_EQ(values(m.grid), (std::vector<int>{100, 0, -1}));  // 0x8000: occ 0.49999
  const GrayImage img = parse_pgm(bytes, "w.pgm");
  EXPECT_EQ(img.maxval, 65535);
  EXPECT_EQ(img.pixels, (std::vector<std::uint16_t>{0, 65535, 32768}));
}

TEST(RosMap, RelativeImagePathAndUnknownKeyWarning) {
  TempDir dir;
  dir.write("rel.pgm", "P2 1 1 255 0");
  const std::string yaml = dir.write("rel.yaml", yaml_with("rel.pgm", "comment: hello\n"));
  const RosMap m = load_ros_map(yaml);
  EXPECT_EQ(values(m.grid), std::vector<int>{100});
  ASSERT_EQ(m.warnings.size(), 1u);
  EXPECT_EQ(m.warnings[0], yaml + ":8: unknown key 'comment' ignored");
}

TEST(RosMap, Turtlebot3World) {
  const RosMap m = load_ros_map(kDir + "turtlebot3_world.yaml");
  EXPECT_EQ(m.grid.width, 384);
  EXPECT_EQ(m.grid.height, 384);
  EXPECT_EQ(m.meta.resolution, 0.05);
  EXPECT_EQ(m.meta.origin, Vec2(-10, -10));
  EXPECT_EQ(m.meta.yaw, 0.0);
  EXPECT_EQ(m.meta.mode, RosMapMode::Trinary);  // no mode key
  // Pixel histogram of the image: 795 x 0, 138722 x 205, 7939 x 254.
  std::int64_t occ = 0, unknown = 0, free = 0;
  for (int v : m.grid.data) (v == 100 ? occ : v == -1 ? unknown : free) += 1;
  EXPECT_EQ(occ, 795);
  EXPECT_EQ(unknown, 138722);
  EXPECT_EQ(free, 7939);
  // First 0 pixel in file order is at image (184, 132), followed by a 254 pixel.
  EXPECT_EQ(m.grid.at(184, 383 - 132), 100);
  EXPECT_EQ(m.grid.at(185, 383 - 132), 0);
  EXPECT_EQ(m.grid.at(0, 383), -1);

  const RosWorld w = ros_map_to_world(m);
  EXPECT_EQ(w.blocked_cells, 795 + 138722);
  EXPECT_EQ(w.rectangles, w.world.obstacles().size());
  EXPECT_EQ(w.world.bounds().min, Vec2(-10, -10));
  EXPECT_EQ(w.world.bounds().max, Vec2(-10 + 384 * 0.05, -10 + 384 * 0.05));
  auto centre = [](int x, int y) { return Vec2(-10 + (x + 0.5) * 0.05, -10 + (y + 0.5) * 0.05); };
  EXPECT_TRUE(w.world.in_obstacle(centre(184, 251)));
  EXPECT_FALSE(w.world.in_obstacle(centre(185, 251)));
  EXPECT_TRUE(w.world.in_obstacle(centre(0, 0)));  // unknown

  RosMapOptions opt;
  opt.unknown_is_free = true;
  const RosWorld wf = ros_map_to_world(m, opt);
  EXPECT_EQ(wf.blocked_cells, 795);
  EXPECT_FALSE(wf.world.in_obstacle(centre(0, 0)));
  EXPECT_TRUE(wf.world.in_obstacle(centre(184, 251)));
  EXPECT_EQ(*wf.world.occupied_fraction(), 795.0 / (384.0 * 384.0));
}

TEST(RosMap, PgmErrors) {
  auto err = [](const std::string& bytes) {
    return expect_error([&] { parse_pgm(bytes, "x.pgm"); });
  };
  InputError e = err("hello world");
  EXPECT_EQ(e.line, 1);
  EXPECT_NE(e.message.find("not a PGM"), std::string::npos);
  e = err("P6\n1 1\n255\nabc");
  EXPECT_NE(e.message.find("not a PGM"), std::string::npos);
  e = err("\x89PNG\r\n\x1a\nrest");
  EXPECT_NE(e.message.find("PNG"), std::string::npos);
  e = err("P5\n10 10\n255\n" + std::string(50, '\0'));
  EXPECT_NE(e.message.find("truncated"), std::string::npos);
  EXPECT_NE(e.message.find("100 bytes"), std::string::npos);
  e = err("P5\n10 10\n");
  EXPECT_NE(e.message.find("truncated"), std::string::npos);
  e = err("P2\n2 2\n255\n0 0\n0\n");
  EXPECT_EQ(e.line, 6);
  EXPECT_NE(e.message.find("truncated"), std::string::npos);
  e = err("P2\n2 1\n100\n0 101\n");
  EXPECT_EQ(e.line, 4);
  EXPECT_NE(e.message.find("maxval"), std::string::npos);
  e = err("P5\n1 1\n100\n\x65");
  EXPECT_NE(e.message.find("maxval"), std::string::npos);
  e = err("P2\n0 5\n255\n");
  EXPECT_NE(e.message.find("limits"), std::string::npos);
  e = err("P2\n20000 2\n255\n");
  EXPECT_NE(e.message.find("limits"), std::string::npos);
  e = err("P2\n2 x\n255\n");
  EXPECT_EQ(e.line, 2);
  e = err("P2\n2 2\n70000\n");
  EXPECT_NE(e.message.find("maxval"), std::string::npos);
}

TEST(RosMap, ImageErrorsNameTheRightFile) {
  TempDir dir;
  const std::string txt = dir.write("notpgm.pgm", "just text\n");
  InputError e = expect_error([&] { load_ros_map(dir.write("a.yaml", yaml_with(txt, ""))); });
  EXPECT_EQ(e.file, txt);
  EXPECT_NE(e.message.find("not a PGM"), std::string::npos);
  const std::string yaml = dir.write("b.yaml", yaml_with("missing.pgm", ""));
  e = expect_error([&] { load_ros_map(yaml); });
  EXPECT_EQ(e.file, yaml);
  EXPECT_EQ(e.line, 1);
  EXPECT_NE(e.message.find("missing.pgm"), std::string::npos);
}

TEST(RosMap, YamlErrors) {
  auto err = [](const std::string& text) {
    return expect_error([&] { parse_ros_map_yaml(text, "m.yaml", "", nullptr); });
  };
  const std::string ok = yaml_with("a.pgm", "");
  EXPECT_NO_THROW(parse_ros_map_yaml(ok, "m.yaml", "", nullptr));

  InputError e = err("- just\n- a list\n");
  EXPECT_NE(e.message.find("mapping"), std::string::npos);
  e = err("");
  EXPECT_EQ(e.line, 1);
  e = err("image: a.pgm\nresolution: [0.1\n");
  EXPECT_NE(e.message.find("invalid YAML"), std::string::npos);
  EXPECT_GT(e.line, 0);

  auto replace = [&](const std::string& from, const std::string& to) {
    std::string s = ok;
    s.replace(s.find(from), from.size(), to);
    return s;
  };
  e = err(replace("resolution: 0.1\n", ""));
  EXPECT_NE(e.message.find("'resolution'"), std::string::npos);
  EXPECT_EQ(e.line, 0);
  e = err(replace("resolution: 0.1", "resolution: abc"));
  EXPECT_EQ(e.line, 2);
  EXPECT_EQ(e.col, 13);
  e = err(replace("resolution: 0.1", "resolution: -1"));
  EXPECT_EQ(e.line, 2);
  e = err(replace("resolution: 0.1", "resolutoin: 0.1"));  // typo: missing key
  EXPECT_NE(e.message.find("'resolution'"), std::string::npos);
  e = err(replace("origin: [2.0, 3.0, 0.0]", "origin: [2.0, 3.0]"));
  EXPECT_EQ(e.line, 3);
  EXPECT_NE(e.message.find("3 numbers"), std::string::npos);
  e = err(replace("origin: [2.0, 3.0, 0.0]", "origin: [2.0, x, 0.0]"));
  EXPECT_EQ(e.line, 3);
  EXPECT_EQ(e.col, 15);
  e = err(replace("origin: [2.0, 3.0, 0.0]", "origin: 5"));
  EXPECT_EQ(e.line, 3);
  e = err(replace("mode: trinary", "mode: ternary"));
  EXPECT_EQ(e.line, 7);
  EXPECT_NE(e.message.find("'ternary'"), std::string::npos);
  e = err(replace("negate: 0", "negate: maybe"));
  EXPECT_EQ(e.line, 6);
  e = err(replace("occupied_thresh: 0.65", "occupied_thresh: 1.5"));
  EXPECT_EQ(e.line, 4);
  EXPECT_NE(e.message.find("[0, 1]"), std::string::npos);
  e = err(replace("free_thresh: 0.196", "free_thresh: -0.1"));
  EXPECT_EQ(e.line, 5);
  e = err(replace("free_thresh: 0.196", "free_thresh: 0.7"));
  EXPECT_EQ(e.line, 5);
  EXPECT_NE(e.message.find("free_thresh < occupied_thresh"), std::string::npos);
  e = err(replace("image: a.pgm", "image: \"\""));
  EXPECT_EQ(e.line, 1);
  e = err(replace("image: a.pgm", "image: [a, b]"));
  EXPECT_EQ(e.line, 1);
  e = err(ok + "resolution: 0.2\n");
  EXPECT_EQ(e.line, 8);
  EXPECT_NE(e.message.find("duplicate"), std::string::npos);
}

TEST(RosMap, ObstacleThresholdOption) {
  TempDir dir;
  const std::string pgm = dir.write("p.pgm", "P2\n3 1\n255\n0 128 255\n");
  const RosMap m = load_ros_map(dir.write("s.yaml", yaml_with(pgm, "", "scale")));
  EXPECT_EQ(values(m.grid), (std::vector<int>{100, 67, 0}));
  RosMapOptions opt;
  EXPECT_EQ(ros_map_to_world(m, opt).blocked_cells, 1);
  opt.obstacle_min = 50;
  EXPECT_EQ(ros_map_to_world(m, opt).blocked_cells, 2);
  opt.obstacle_min = 0;
  EXPECT_THROW(ros_map_to_world(m, opt), InputError);
}

}  // namespace
}  // namespace ripsnav
