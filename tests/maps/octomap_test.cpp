#include "maps/octomap.hpp"

#include <gtest/gtest.h>
#include <octomap/OcTree.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "maps/input_error.hpp"
#include "maps/scenario.hpp"
#include "test_util.hpp"

namespace ripsnav {
namespace {

using test::expect_error;
using test::slurp;

namespace fs = std::filesystem;
const std::string kGeb079 = std::string(RIPSNAV_TEST_DATA) + "/octomap/geb079.bt";

class TempDir {
 public:
  TempDir() {
    path_ = fs::path(::testing::TempDir()) /
            ("ripsnav_octomap_" + std::to_string(::getpid()) + "_" +
             ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(path_);
  }
  ~TempDir() { fs::remove_all(path_); }
  std::string file(const std::string& name, const std::string& bytes) const {
    const std::string p = (path_ / name).string();
    std::ofstream(p, std::ios::binary) << bytes;
    return p;
  }
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

// The centre of voxel index (i, j, k) at resolution res.
octomap::point3d centre(int i, int j, int k, double res) {
  return octomap::point3d(static_cast<float>((i + 0.5) * res), static_cast<float>((j + 0.5) * res),
                          static_cast<float>((k + 0.5) * res));
}

// A tree written by OctoMap itself (writeBinary prunes equal siblings into coarser leaves).
std::string tree_bytes(double res, const std::vector<std::array<int, 3>>& occupied,
                       const std::vector<std::array<int, 3>>& free) {
  octomap::OcTree t(res);
  for (const auto& v : occupied)
    t.setNodeValue(centre(v[0], v[1], v[2], res), t.getClampingThresMaxLog());
  for (const auto& v : free)
    t.setNodeValue(centre(v[0], v[1], v[2], res), t.getClampingThresMinLog());
  std::ostringstream out;
  EXPECT_TRUE(t.writeBinary(out));
  return out.str();
}

Vec3 at(const octomap::point3d& p) { return Vec3(p.x(), p.y(), p.z()); }

// ---- hand-built trees ----

// Occupied: a row of three voxels and one more two layers up; free: the row next to it.
const std::vector<std::array<int, 3>> kRowOcc = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {0, 0, 2}};
const std::vector<std::array<int, 3>> kRowFree = {{0, 1, 0}, {1, 1, 0}, {2, 1, 0}};

TEST(OctoMap, TinyTreeUnknownFreeGivesExactlyTheOccupiedBoxes) {
  OctoMapOptions o;
  o.unknown_is_free = true;
  const OctoMapWorld w = octomap_to_world(tree_bytes(1.0, kRowOcc, kRowFree), "tiny.bt", o);
  EXPECT_EQ(w.resolution, 1.0);
  EXPECT_EQ(w.occupied_leaves, 4);
  EXPECT_EQ(w.free_leaves, 3);
  EXPECT_TRUE(w.warnings.empty());
  const std::vector<VoxelBox> expected = {{{0, 0, 0}, {3, 1, 1}}, {{0, 0, 2}, {1, 1, 3}}};
  EXPECT_EQ(w.boxes, expected);
  // The grid is the box of the occupied leaves only; bounds are those of every known leaf.
  EXPECT_EQ(w.grid_lo, (std::array<std::int64_t, 3>{0, 0, 0}));
  EXPECT_EQ(w.grid_hi, (std::array<std::int64_t, 3>{3, 1, 3}));
  EXPECT_EQ(w.occupied_voxels, 4);
  EXPECT_EQ(w.world.bounds().min, Vec3(0, 0, 0));
  EXPECT_EQ(w.world.bounds().max, Vec3(3, 2, 3));
  ASSERT_EQ(w.world.triangles().size(), 24u);
  ASSERT_EQ(w.world.components().size(), 2u);
  EXPECT_TRUE(w.world.all_closed());
  // Grown by res / 2^20 so that the boxes share no vertex.
  const double g = std::ldexp(1.0, -20);
  EXPECT_EQ(w.world.components()[0].box.min, Vec3(-g, -g, -g));
  EXPECT_EQ(w.world.components()[0].box.max, Vec3(3 + g, 1 + g, 1 + g));
  EXPECT_EQ(w.world.locate(Vec3(2.5, 0.5, 0.5)), PointLocation::Inside);
  EXPECT_EQ(w.world.locate(Vec3(0.5, 0.5, 2.5)), PointLocation::Inside);
  EXPECT_TRUE(w.world.in_free_space(Vec3(0.5, 0.5, 1.5)));  // unknown, counted free
  EXPECT_TRUE(w.world.in_free_space(Vec3(1.5, 1.5, 0.5)));  // free
}

TEST(OctoMap, TinyTreeUnknownOccupiedFillsTheBoundsAndMerges) {
  const OctoMapWorld w = octomap_to_world(tree_bytes(1.0, kRowOcc, kRowFree), "tiny.bt");
  // Grid 3 x 2 x 3: 4 occupied, 3 free, 11 unknown voxels; the 15 blocked ones in two boxes.
  EXPECT_EQ(w.grid_lo, (std::array<std::int64_t, 3>{0, 0, 0}));
  EXPECT_EQ(w.grid_hi, (std::array<std::int64_t, 3>{3, 2, 3}));
  EXPECT_EQ(w.occupied_voxels, 4);
  EXPECT_EQ(w.free_voxels, 3);
  EXPECT_EQ(w.unknown_voxels, 11);
  const std::vector<VoxelBox> expected = {{{0, 0, 0}, {3, 1, 3}}, {{0, 1, 1}, {3, 2, 3}}};
  EXPECT_EQ(w.boxes, expected);
  ASSERT_EQ(w.warnings.size(), 1u);  // 11 of 18 unknown
  EXPECT_NE(w.warnings[0].find("11 of the 18 voxels"), std::string::npos) << w.warnings[0];
  EXPECT_TRUE(w.world.all_closed());
  EXPECT_TRUE(w.world.in_obstacle(Vec3(0.5, 0.5, 1.5)));  // unknown
  EXPECT_TRUE(w.world.in_free_space(Vec3(1.5, 1.5, 0.5)));
}

TEST(OctoMap, PrunedLeavesAndNegativeIndices) {
  // A 2 x 2 x 2 block of occupied voxels is written as one depth-15 leaf.
  std::vector<std::array<int, 3>> occ = {{-1, -3, -1}};
  for (int x = 4; x < 6; ++x)
    for (int y = 4; y < 6; ++y)
      for (int z = 4; z < 6; ++z) occ.push_back({x, y, z});
  OctoMapOptions o;
  o.unknown_is_free = true;
  const OctoMapWorld w = octomap_to_world(tree_bytes(0.25, occ, {}), "block.bt", o);
  EXPECT_EQ(w.occupied_leaves, 2);
  EXPECT_EQ(w.occupied_voxels, 9);
  const std::vector<VoxelBox> expected = {{{-1, -3, -1}, {0, -2, 0}}, {{4, 4, 4}, {6, 6, 6}}};
  EXPECT_EQ(w.boxes, expected);
  EXPECT_EQ(w.world.bounds().min, Vec3(-0.25, -0.75, -0.25));
  EXPECT_EQ(w.world.bounds().max, Vec3(1.5, 1.5, 1.5));
  EXPECT_TRUE(w.world.in_obstacle(Vec3(1.25, 1.25, 1.25)));  // inside the block
  EXPECT_TRUE(w.world.in_obstacle(Vec3(-0.125, -0.625, -0.125)));
  EXPECT_TRUE(w.world.in_free_space(Vec3(0.5, 0.5, 0.5)));
}

TEST(OctoMap, ExplicitBoundsBoundTheUnknownSpace) {
  OctoMapOptions o;
  o.bounds = Aabb3{Vec3(-1, 0, 0), Vec3(3, 2, 2.5)};  // not on voxel boundaries in z
  const OctoMapWorld w = octomap_to_world(tree_bytes(1.0, kRowOcc, kRowFree), "tiny.bt", o);
  EXPECT_EQ(w.world.bounds().min, Vec3(-1, 0, 0));
  EXPECT_EQ(w.world.bounds().max, Vec3(3, 2, 2.5));
  EXPECT_EQ(w.grid_lo, (std::array<std::int64_t, 3>{-1, 0, 0}));
  EXPECT_EQ(w.grid_hi, (std::array<std::int64_t, 3>{3, 2, 3}));  // covers z up to 2.5
  EXPECT_EQ(w.unknown_voxels, 4 * 2 * 3 - 4 - 3);
  EXPECT_TRUE(w.world.in_obstacle(Vec3(-0.5, 1.5, 0.5)));
  EXPECT_TRUE(w.world.in_free_space(Vec3(2.5, 1.5, 0.5)));
  // Bounds beyond the octree's key range are unknown space.
  o.bounds = Aabb3{Vec3(-40000, 0, 0), Vec3(-39999, 1, 1)};
  const OctoMapWorld far = octomap_to_world(tree_bytes(1.0, kRowOcc, kRowFree), "tiny.bt", o);
  EXPECT_EQ(far.unknown_voxels, 1);
  EXPECT_EQ(far.boxes.size(), 1u);
}

TEST(OctoMap, OnlyFreeLeavesGiveAnEmptyWorldWhenUnknownIsFree) {
  OctoMapOptions o;
  o.unknown_is_free = true;
  const OctoMapWorld w = octomap_to_world(tree_bytes(0.5, {}, kRowFree), "free.bt", o);
  EXPECT_TRUE(w.boxes.empty());
  EXPECT_TRUE(w.world.triangles().empty());
  EXPECT_EQ(w.world.bounds().max, Vec3(1.5, 1, 0.5));
  EXPECT_TRUE(w.world.in_free_space(Vec3(0.75, 0.75, 0.25)));
}

TEST(OctoMap, VoxelLimitIsCheckedBeforeAllocating) {
  OctoMapOptions o;
  o.max_voxels = 17;  // the grid has 18
  const InputError e =
      expect_error([&] { octomap_to_world(tree_bytes(1.0, kRowOcc, kRowFree), "tiny.bt", o); });
  EXPECT_EQ(e.file, "tiny.bt");
  EXPECT_NE(e.message.find("more than 17 voxels"), std::string::npos) << e.what();
  EXPECT_NE(e.message.find("unknown: free"), std::string::npos) << e.what();
  o.bounds = Aabb3{Vec3(-1e12, -1e12, -1e12), Vec3(1e12, 1e12, 1e12)};
  o.max_voxels = kMaxOctoMapVoxels;
  expect_error([&] { octomap_to_world(tree_bytes(1.0, kRowOcc, kRowFree), "tiny.bt", o); });
  o.unknown_is_free = true;  // only the occupied box needs a grid
  EXPECT_EQ(octomap_to_world(tree_bytes(1.0, kRowOcc, kRowFree), "tiny.bt", o).boxes.size(), 2u);
}

TEST(OctoMap, MergeVoxelsCoversExactlyTheBlockedCells) {
  const std::array<std::int64_t, 3> dims{5, 4, 3};
  std::vector<std::uint8_t> cells(60);
  std::uint32_t s = 12345;
  for (auto& c : cells) {
    s = s * 1103515245u + 12345u;
    c = (s >> 16) % 3 != 0;
  }
  const std::vector<std::uint8_t> original = cells;
  const std::vector<VoxelBox> boxes = merge_voxels(dims, cells);
  std::vector<int> covered(60, 0);
  for (const VoxelBox& b : boxes)
    for (std::int64_t z = b.lo[2]; z < b.hi[2]; ++z)
      for (std::int64_t y = b.lo[1]; y < b.hi[1]; ++y)
        for (std::int64_t x = b.lo[0]; x < b.hi[0]; ++x) ++covered[(z * 4 + y) * 5 + x];
  for (int i = 0; i < 60; ++i) EXPECT_EQ(covered[i], original[i] ? 1 : 0) << i;
  EXPECT_EQ(cells, std::vector<std::uint8_t>(60, 0));
  std::vector<std::uint8_t> full(60, 1);
  EXPECT_EQ(merge_voxels(dims, full), (std::vector<VoxelBox>{{{0, 0, 0}, {5, 4, 3}}}));
}

// ---- geb079.bt (OctoMap's example scan) ----

struct Geb079 {
  octomap::OcTree tree{0.1};
  Geb079() { EXPECT_TRUE(tree.readBinary(kGeb079)); }
};

TEST(OctoMapGeb079, LoadsIntoFewBoxesThatHoldEveryOccupiedLeaf) {
  const Geb079 g;
  for (const bool unknown_free : {true, false}) {
    SCOPED_TRACE(unknown_free ? "unknown free" : "unknown occupied");
    OctoMapOptions o;
    o.unknown_is_free = unknown_free;
    const auto t0 = std::chrono::steady_clock::now();
    const OctoMapWorld w = load_octomap(kGeb079, o);
    const double ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    std::printf(
        "geb079 unknown=%s: %zu boxes, %zu triangles, %lld occupied voxels, %lld unknown, "
        "load %.0f ms\n",
        unknown_free ? "free" : "occupied", w.boxes.size(), w.world.triangles().size(),
        static_cast<long long>(w.occupied_voxels), static_cast<long long>(w.unknown_voxels), ms);
    EXPECT_EQ(w.resolution, 0.08);
    EXPECT_EQ(w.nodes, 532566u);
    EXPECT_EQ(w.occupied_leaves + w.free_leaves,
              static_cast<std::int64_t>(g.tree.getNumLeafNodes()));
    EXPECT_EQ(w.occupied_voxels, 185673);
    EXPECT_TRUE(w.world.all_closed());
    EXPECT_EQ(w.world.triangles().size(), 12 * w.boxes.size());
    // The merge keeps the world small: one box per blocked voxel would be 185673 boxes
    // (2.2 M triangles) with unknown free and 2600932 (31 M triangles) with unknown occupied.
    // A scan's walls are ragged, so the boxes stay small there (6.7 voxels on average).
    const std::int64_t blocked = w.occupied_voxels + (unknown_free ? 0 : w.unknown_voxels);
    EXPECT_EQ(w.boxes.size(), unknown_free ? 27752u : 57096u);
    EXPECT_LT(6 * static_cast<std::int64_t>(w.boxes.size()), blocked);
    std::int64_t volume = 0;
    for (const VoxelBox& b : w.boxes) volume += b.volume();
    EXPECT_EQ(volume, blocked);
    // Bounds: the box of the known leaves, exact on the voxel grid.
    double x0, y0, z0, x1, y1, z1;
    g.tree.getMetricMin(x0, y0, z0);
    g.tree.getMetricMax(x1, y1, z1);
    EXPECT_NEAR(w.world.bounds().min.x(), x0, 1e-5);
    EXPECT_NEAR(w.world.bounds().max.z(), z1, 1e-5);
    EXPECT_EQ(w.world.bounds().min, Vec3(-100 * 0.08, -94 * 0.08, -4 * 0.08));

    std::int64_t occupied = 0, free_checked = 0;
    for (auto it = g.tree.begin_leafs(), end = g.tree.end_leafs(); it != end; ++it) {
      const Vec3 c = at(it.getCoordinate());
      if (g.tree.isNodeOccupied(*it)) {
        ++occupied;
        // A coarse leaf's centre is a corner of finer voxels, so it may sit on a face of the merged
        // boxes (which face depends on float rounding of OctoMap's coordinates): inside the closed
        // obstacle set either way.
        ASSERT_NE(w.world.locate(c), PointLocation::Outside) << c.transpose();
      } else if (++free_checked % 7 == 0) {
        ASSERT_TRUE(w.world.in_free_space(c)) << c.transpose();
      }
    }
    EXPECT_EQ(occupied, w.occupied_leaves);
  }
}

TEST(OctoMapGeb079, UnknownPolicyDecidesUnobservedSpace) {
  const Geb079 g;
  OctoMapOptions o;
  o.unknown_is_free = true;
  const OctoMapWorld free = load_octomap(kGeb079, o);
  const OctoMapWorld occ = load_octomap(kGeb079);
  EXPECT_GT(occ.boxes.size(), free.boxes.size());
  EXPECT_GT(occ.unknown_voxels, 0);
  EXPECT_EQ(occ.occupied_voxels + occ.free_voxels + occ.unknown_voxels, 487 * 187 * 39);
  ASSERT_EQ(occ.warnings.size(), 1u);  // most of the box was never observed
  // Unobserved voxel centres inside the bounds: obstacle in one world, free space in the other.
  int checked = 0;
  for (int i = -100; i < 387 && checked < 200; i += 3)
    for (int j = -94; j < 93 && checked < 200; j += 5) {
      const octomap::point3d p = centre(i, j, 20, 0.08);
      if (g.tree.search(p) != nullptr) continue;
      const Vec3 c = at(p);
      ASSERT_TRUE(occ.world.in_obstacle(c)) << c.transpose();
      ASSERT_TRUE(free.world.in_free_space(c)) << c.transpose();
      ++checked;
    }
  EXPECT_EQ(checked, 200);
}

// ---- bad inputs ----

TEST(OctoMapErrors, EmptyFileAndWrongHeaderNameTheFile) {
  TempDir dir;
  const std::string empty = dir.file("empty.bt", "");
  InputError e = expect_error([&] { load_octomap(empty); });
  EXPECT_EQ(e.file, empty);
  EXPECT_EQ(e.line, 1);
  EXPECT_NE(e.message.find("empty"), std::string::npos) << e.what();

  const std::string off = dir.file("cube.bt", "OFF\n8 6 0\n");
  e = expect_error([&] { load_octomap(off); });
  EXPECT_EQ(e.file, off);
  EXPECT_EQ(std::string(e.what()),
            off +
                ":1: not an OctoMap binary file: expected the first line to start with "
                "'# Octomap OcTree binary file', got 'OFF'");

  const std::string ot = dir.file("full.bt", "# Octomap OcTree file\nid OcTree\n");
  e = expect_error([&] { load_octomap(ot); });
  EXPECT_NE(e.message.find(".ot file"), std::string::npos) << e.what();

  e = expect_error([&] { load_octomap((dir.path() / "missing.bt").string()); });
  EXPECT_EQ(e.file, (dir.path() / "missing.bt").string());
}

TEST(OctoMapErrors, BadHeaderFields) {
  const std::string head = "# Octomap OcTree binary file\n";
  struct Case {
    std::string text;
    std::string message;
  };
  const std::vector<Case> cases = {
      {head + "id OcTree\nsize 3\nres 0.1\n", "x.bt:4: truncated OctoMap header: no 'data' line"},
      {head + "size 3\nres 0.1\ndata\n", "x.bt:4: OctoMap header: missing 'id'"},
      {head + "id OcTree\nres 0.1\ndata\n", "x.bt:4: OctoMap header: missing 'size'"},
      {head + "id OcTree\nsize 3\ndata\n", "x.bt:4: OctoMap header: missing 'res'"},
      {head + "id OcTree\nsize -3\nres 0.1\ndata\n",
       "x.bt:3: header: expected a node count after 'size', got '-3'"},
      {head + "id OcTree\nsize 3\nres 0\ndata\n",
       "x.bt:4: header: expected a resolution in (0, 1e+06] after 'res', got '0'"},
      {head + "id OcTree\nsize 3\nres\n0.1\ndata\n",
       "x.bt:4: header: expected a value after 'res'"},
      {head + "id OcTree\nsize 0\nres 0.1\ndata\n", "x.bt: the octree is empty (size 0)"},
      {head + "id OcTree\nsize 99999999999\nres 0.1\ndata\n",
       "x.bt: the octree has 99999999999 nodes, more than the limit of 16777216"},
  };
  for (const Case& c : cases) {
    const InputError e = expect_error([&] { octomap_to_world(c.text, "x.bt"); });
    EXPECT_EQ(std::string(e.what()), c.message) << c.text;
  }
}

TEST(OctoMapErrors, TruncatedOrCorruptDataNameTheFile) {
  TempDir dir;
  const std::string bytes = slurp(kGeb079);
  ASSERT_EQ(bytes.size(), 208986u);
  // Cut in the middle of the node data.
  const std::string cut = dir.file("cut.bt", bytes.substr(0, 100000));
  InputError e = expect_error([&] { load_octomap(cut); });
  EXPECT_EQ(e.file, cut);
  EXPECT_NE(e.message.find("truncated octree data"), std::string::npos) << e.what();
  // Header only.
  const std::string header = dir.file("header.bt", bytes.substr(0, 142));
  e = expect_error([&] { load_octomap(header); });
  EXPECT_NE(e.message.find("truncated octree data: node 1 of 532566"), std::string::npos)
      << e.what();
  // A header whose size does not match the data.
  std::string wrong = bytes;
  wrong.replace(wrong.find("size 532566"), 11, "size 532567");
  e = expect_error([&] { load_octomap(dir.file("size.bt", wrong)); });
  EXPECT_NE(e.message.find("octree data hold 532566 nodes, the header says size 532567"),
            std::string::npos)
      << e.what();
  wrong.replace(wrong.find("size 532567"), 11, "size 532565");
  e = expect_error([&] { load_octomap(dir.file("size2.bt", wrong)); });
  EXPECT_NE(e.message.find("more nodes than the header's size 532565"), std::string::npos)
      << e.what();
  // Inner nodes all the way down: the 16th level cannot have children.
  std::string deep = "# Octomap OcTree binary file\nid OcTree\nsize 17\nres 0.1\ndata\n";
  for (int k = 0; k < 16; ++k) deep += std::string("\x03\x00", 2);
  e = expect_error([&] { octomap_to_world(deep, "deep.bt"); });
  EXPECT_NE(e.message.find("depth 16"), std::string::npos) << e.what();
  // Trailing bytes are only a warning.
  const OctoMapWorld w = octomap_to_world(bytes + "xyz", "trail.bt", {std::nullopt, true});
  ASSERT_EQ(w.warnings.size(), 1u);
  EXPECT_EQ(w.warnings[0], "trail.bt: 3 bytes after the octree data ignored");
}

TEST(OctoMapErrors, HeaderCommentsAndUnknownKeywordsAreSkipped) {
  std::string bytes = tree_bytes(1.0, kRowOcc, kRowFree);
  const std::size_t id = bytes.find("id OcTree");
  ASSERT_NE(id, std::string::npos);
  bytes.insert(id, "# a comment\ncolour red\n");
  const OctoMapWorld w = octomap_to_world(bytes, "x.bt", {std::nullopt, true});
  EXPECT_EQ(w.boxes.size(), 2u);
  ASSERT_EQ(w.warnings.size(), 1u);
  EXPECT_NE(w.warnings[0].find("unknown OctoMap header keyword 'colour'"), std::string::npos);
}

// ---- scenarios ----

TEST(OctoMapScenario, BtFilesAreOctoMapsWithBoundsAndUnknown) {
  const std::string text =
      "dim: 3\nmap: {file: ../data/octomap/geb079.bt, unknown: free, bounds: {min: [-8, -7.5, "
      "-0.3], max: [30, 7.4, 2.8]}}\nradius: 1\nrobots: {count: 4, radius: 0.1, start: [0, 0, "
      "1]}\ngoal: {position: [5, 0, 1]}\n";
  const Scenario s = parse_scenario(text, std::string(RIPSNAV_TEST_DATA) + "/s.yaml");
  EXPECT_EQ(s.map.source, MapSource::OctoMap);
  EXPECT_EQ(s.map.unknown, UnknownCells::Free);
  EXPECT_EQ(s.map.bounds_min, (std::vector<double>{-8, -7.5, -0.3}));
  EXPECT_EQ(to_string(s.map.source), std::string("octomap"));
  const std::string yaml = resolved_yaml(s);
  EXPECT_NE(yaml.find("  format: octomap\n"), std::string::npos) << yaml;
  EXPECT_NE(yaml.find("  unknown: free\n"), std::string::npos) << yaml;
  EXPECT_EQ(parse_scenario(yaml, s.file), s);
  const ScenarioWorld w = load_world(s);
  const World3& w3 = std::get<World3>(w.world);
  EXPECT_EQ(w3.bounds().min, Vec3(-8, -7.5, -0.3));
  // Defaults: unknown occupied, bounds from the octree; also emitted.
  const Scenario d = parse_scenario(
      "dim: 3\nmap: {file: x.BT}\nradius: 1\nrobots: {count: 4, radius: 0.1, start: [0, 0, 1]}\n"
      "goal: {position: [5, 0, 1]}\n",
      "/a/s.yaml");
  EXPECT_EQ(d.map.source, MapSource::OctoMap);
  EXPECT_EQ(d.map.unknown, UnknownCells::Occupied);
  EXPECT_TRUE(d.map.bounds_min.empty());
  EXPECT_NE(resolved_yaml(d).find("  unknown: occupied\n"), std::string::npos);
  EXPECT_EQ(parse_scenario(resolved_yaml(d), d.file), d);
  const Scenario f = parse_scenario(
      "dim: 3\nmap: {file: x.dat, format: octomap}\nradius: 1\nrobots: {count: 4, radius: 0.1, "
      "start: [0, 0, 1]}\ngoal: {position: [5, 0, 1]}\n",
      "/a/s.yaml");
  EXPECT_EQ(f.map.source, MapSource::OctoMap);
}

TEST(OctoMapScenario, WrongDimAndOptionsAreRefused) {
  const std::string rest =
      "radius: 1\nrobots: {count: 4, radius: 0.1, start: [0, 0]}\n"
      "goal: {position: [5, 0]}\n";
  InputError e =
      expect_error([&] { parse_scenario("dim: 2\nmap: {file: a.bt}\n" + rest, "s.yaml"); });
  EXPECT_EQ(std::string(e.what()), "s.yaml:1:6: dim: expected 3 for an octomap map, got 2");
  e = expect_error(
      [&] { parse_scenario("dim: 3\nmap: {file: a.bt, resolution: 2}\n" + rest, "s.yaml"); });
  EXPECT_EQ(std::string(e.what()),
            "s.yaml:2:19: map.resolution: not an option of an octomap map (allowed: file format "
            "bounds unknown)");
  e = expect_error(
      [&] { parse_scenario("dim: 3\nmap: {file: a.bt, unknown: maybe}\n" + rest, "s.yaml"); });
  EXPECT_NE(e.message.find("map.unknown: expected one of occupied free"), std::string::npos);
}

TEST(OctoMapScenario, PresetValidates) {
  const std::string preset = std::string(RIPSNAV_SOURCE_DIR) + "/maps/presets/octomap_geb079.yaml";
  const Scenario s = load_scenario(preset);
  EXPECT_EQ(s.map.source, MapSource::OctoMap);
  EXPECT_EQ(fs::path(s.map.file), fs::path(kGeb079).lexically_normal());
  const ScenarioWorld w = load_world(s);
  EXPECT_NO_THROW(check_against_world(s, w));
}

}  // namespace
}  // namespace ripsnav
