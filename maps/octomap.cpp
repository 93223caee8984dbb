#include "maps/octomap.hpp"

#include <octomap/OcTree.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>
#include <memory>
#include <sstream>
#include <utility>

#include "maps/input_error.hpp"
#include "maps/map_text.hpp"

namespace ripsnav {
namespace {

using maptext::quote;

constexpr std::string_view kBinaryHeader = "# Octomap OcTree binary file";
constexpr std::string_view kFullHeader = "# Octomap OcTree file";            // .ot files
constexpr std::int64_t kKeyOffset = std::int64_t{1} << (kOctoMapDepth - 1);  // key of index 0

bool is_space(char c) {
  return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\v' || c == '\f';
}

// Whitespace-separated tokens of the header, with their lines; mirrors OctoMap's `s >> token`.
class HeaderScanner {
 public:
  HeaderScanner(std::string_view bytes, std::size_t pos, int line)
      : bytes_(bytes), pos_(pos), line_(line) {}

  // The next token, or empty at the end of the input.
  std::string_view next() {
    while (pos_ < bytes_.size() && is_space(bytes_[pos_])) {
      if (bytes_[pos_] == '\n') ++line_;
      ++pos_;
    }
    const std::size_t start = pos_;
    while (pos_ < bytes_.size() && !is_space(bytes_[pos_])) ++pos_;
    return bytes_.substr(start, pos_ - start);
  }
  // Skips past the next '\n' (or to the end).
  void skip_line() {
    const std::size_t nl = bytes_.find('\n', pos_);
    pos_ = nl == std::string_view::npos ? bytes_.size() : nl + 1;
    if (nl != std::string_view::npos) ++line_;
  }
  std::size_t pos() const { return pos_; }
  int line() const { return line_; }

 private:
  std::string_view bytes_;
  std::size_t pos_;
  int line_;
};

// Depth-first check of the binary node stream, bounded by the data and the depth limit.
class NodeChecker {
 public:
  NodeChecker(std::string_view data, const std::string& file, std::uint64_t expected)
      : data_(data), file_(file), expected_(expected) {}

  // Node at `depth` (root: 0) whose two bytes come next.
  void node(int depth) {
    if (pos_ + 2 > data_.size())
      throw InputError(file_, "truncated octree data: node " + std::to_string(read_ + 1) + " of " +
                                  std::to_string(expected_) + " needs 2 bytes at data offset " +
                                  std::to_string(pos_) + ", the data end at " +
                                  std::to_string(data_.size()));
    const auto b0 = static_cast<unsigned char>(data_[pos_]);
    const auto b1 = static_cast<unsigned char>(data_[pos_ + 1]);
    pos_ += 2;
    ++read_;
    std::array<bool, 8> inner{};
    for (int i = 0; i < 8; ++i) {
      const unsigned code = ((i < 4 ? b0 : b1) >> (2 * (i % 4))) & 3u;
      if (code == 0) continue;
      if (++count_ > expected_)
        throw InputError(file_, "octree data hold more nodes than the header's size " +
                                    std::to_string(expected_));
      if (code == 3) {
        if (depth + 1 >= kOctoMapDepth)
          throw InputError(file_, "corrupt octree data: a node at depth " +
                                      std::to_string(kOctoMapDepth) +
                                      " (the finest) is marked as having children (data offset " +
                                      std::to_string(pos_ - 2) + ")");
        inner[i] = true;
      }
    }
    for (int i = 0; i < 8; ++i)
      if (inner[i]) node(depth + 1);
  }

  std::size_t end() const { return pos_; }
  std::uint64_t count() const { return count_; }

 private:
  std::string_view data_;
  const std::string& file_;
  std::uint64_t expected_;
  std::size_t pos_ = 0;
  std::uint64_t read_ = 0;   // nodes whose bytes were read
  std::uint64_t count_ = 1;  // nodes created, root included (OctoMap's size())
};

std::string fmt(double v) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

// Voxel index range [lo, hi) whose voxels [i res, (i+1) res] cover [a, b]; exact in the same
// products the boxes use.
std::pair<double, double> cover_range(double a, double b, double res) {
  double lo = std::floor(a / res);
  double hi = std::ceil(b / res);
  while (lo * res > a) lo -= 1;
  while (hi * res < b) hi += 1;
  if (hi <= lo) hi = lo + 1;
  return {lo, hi};
}

// Outward-oriented quads as triangle pairs.
void quad(std::vector<Triangle3>& out, const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) {
  out.push_back({a, b, c});
  out.push_back({a, c, d});
}

void box_triangles(std::vector<Triangle3>& out, const Vec3& lo, const Vec3& hi) {
  auto p = [&](int x, int y, int z) {
    return Vec3(x ? hi.x() : lo.x(), y ? hi.y() : lo.y(), z ? hi.z() : lo.z());
  };
  quad(out, p(0, 0, 1), p(1, 0, 1), p(1, 1, 1), p(0, 1, 1));  // +z
  quad(out, p(0, 0, 0), p(0, 1, 0), p(1, 1, 0), p(1, 0, 0));  // -z
  quad(out, p(0, 0, 0), p(1, 0, 0), p(1, 0, 1), p(0, 0, 1));  // -y
  quad(out, p(1, 1, 0), p(0, 1, 0), p(0, 1, 1), p(1, 1, 1));  // +y
  quad(out, p(1, 0, 0), p(1, 1, 0), p(1, 1, 1), p(1, 0, 1));  // +x
  quad(out, p(0, 1, 0), p(0, 0, 0), p(0, 0, 1), p(0, 1, 1));  // -x
}

}  // namespace

OctoMapHeader parse_octomap_header(std::string_view bytes, const std::string& file) {
  if (bytes.empty()) throw InputError(file, 1, "not an OctoMap binary file: the file is empty");
  const std::size_t nl = bytes.find('\n');
  const std::string_view first = bytes.substr(0, nl == std::string_view::npos ? bytes.size() : nl);
  if (!first.starts_with(kBinaryHeader)) {
    if (first.starts_with(kFullHeader))
      throw InputError(file, 1,
                       "an OctoMap .ot file (full node data); expected a binary .bt file, whose "
                       "first line is '" +
                           std::string(kBinaryHeader) + "'");
    throw InputError(file, 1,
                     "not an OctoMap binary file: expected the first line to start with '" +
                         std::string(kBinaryHeader) + "', got " + quote(first));
  }
  OctoMapHeader h;
  HeaderScanner sc(bytes, 0, 1);
  sc.skip_line();
  bool have_id = false, have_size = false, have_res = false, have_data = false;
  int last_line = 1, data_line = 1;
  while (!have_data) {
    const std::string_view tok = sc.next();
    if (tok.empty()) break;
    const int line = sc.line();
    last_line = line;
    auto value = [&](const char* what) {
      const std::string_view v = sc.next();
      if (v.empty() || sc.line() != line)
        throw InputError(file, line, std::string("header: expected a value after '") + what + "'");
      return v;
    };
    if (tok == "data") {
      data_line = line;
      sc.skip_line();
      have_data = true;
    } else if (tok.starts_with("#")) {
      sc.skip_line();
    } else if (tok == "id") {
      h.id = std::string(value("id"));
      have_id = true;
    } else if (tok == "size") {
      const std::string_view v = value("size");
      const auto n = maptext::parse_int(v);
      if (!n || *n < 0)
        throw InputError(file, line, "header: expected a node count after 'size', got " + quote(v));
      h.size = static_cast<std::uint64_t>(*n);
      have_size = true;
    } else if (tok == "res") {
      const std::string_view v = value("res");
      const auto r = maptext::parse_double(v);
      if (!r || !(*r > 0.0) || *r > kMaxOctoMapResolution)
        throw InputError(file, line,
                         "header: expected a resolution in (0, " + fmt(kMaxOctoMapResolution) +
                             "] after 'res', got " + quote(v));
      h.resolution = *r;
      have_res = true;
    } else {
      h.warnings.push_back(InputError::format(
          file, line, 0, "unknown OctoMap header keyword " + quote(tok) + " (line skipped)"));
      sc.skip_line();
    }
  }
  if (!have_data) throw InputError(file, last_line, "truncated OctoMap header: no 'data' line");
  const char* missing = !have_id ? "id" : !have_size ? "size" : !have_res ? "res" : nullptr;
  if (missing != nullptr)
    throw InputError(file, data_line, std::string("OctoMap header: missing '") + missing + "'");
  if (h.id != "OcTree" && h.id != "1")  // "1": OctoMap's deprecated id of OcTree
    h.warnings.push_back(InputError::format(
        file, 0, 0,
        "octree id " + quote(h.id) + " read as an OcTree (the binary encoding is the same)"));
  if (h.size == 0) throw InputError(file, "the octree is empty (size 0)");
  if (h.size > kMaxOctoMapNodes)
    throw InputError(file, "the octree has " + std::to_string(h.size) +
                               " nodes, more than the limit of " +
                               std::to_string(kMaxOctoMapNodes));
  h.data_offset = sc.pos();
  return h;
}

std::vector<VoxelBox> merge_voxels(const std::array<std::int64_t, 3>& dims,
                                   std::span<std::uint8_t> cells) {
  const std::int64_t nx = dims[0], ny = dims[1], nz = dims[2];
  auto at = [&](std::int64_t x, std::int64_t y, std::int64_t z) -> std::uint8_t& {
    return cells[static_cast<std::size_t>((z * ny + y) * nx + x)];
  };
  auto row_set = [&](std::int64_t x0, std::int64_t x1, std::int64_t y, std::int64_t z) {
    for (std::int64_t x = x0; x < x1; ++x)
      if (!at(x, y, z)) return false;
    return true;
  };
  std::vector<VoxelBox> out;
  for (std::int64_t z = 0; z < nz; ++z)
    for (std::int64_t y = 0; y < ny; ++y)
      for (std::int64_t x = 0; x < nx; ++x) {
        if (!at(x, y, z)) continue;
        // Every cell before (x, y, z) in scan order is already covered (zero), so growing
        // only looks at cells ahead.
        std::int64_t x1 = x + 1;
        while (x1 < nx && at(x1, y, z)) ++x1;
        std::int64_t y1 = y + 1;
        while (y1 < ny && row_set(x, x1, y1, z)) ++y1;
        std::int64_t z1 = z + 1;
        auto rect_set = [&](std::int64_t zz) {
          for (std::int64_t yy = y; yy < y1; ++yy)
            if (!row_set(x, x1, yy, zz)) return false;
          return true;
        };
        while (z1 < nz && rect_set(z1)) ++z1;
        for (std::int64_t zz = z; zz < z1; ++zz)
          for (std::int64_t yy = y; yy < y1; ++yy)
            for (std::int64_t xx = x; xx < x1; ++xx) at(xx, yy, zz) = 0;
        out.push_back({{x, y, z}, {x1, y1, z1}});
      }
  return out;
}

namespace {

// Leaves as voxel index ranges, with the boxes of the known and of the occupied leaves.
struct Leaf {
  std::array<std::int64_t, 3> lo;
  std::int64_t span;
  bool occupied;
};
struct Leaves {
  std::vector<Leaf> all;
  std::int64_t occupied = 0, free = 0;
  std::array<std::int64_t, 3> known_lo{}, known_hi{}, occ_lo{}, occ_hi{};
};

// Checks the node stream, lets OctoMap read it and lists the leaves.
Leaves read_leaves(std::string_view data, const OctoMapHeader& h, const std::string& file,
                   std::vector<std::string>& warnings) {
  NodeChecker check(data, file, h.size);
  check.node(0);
  if (check.count() != h.size)
    throw InputError(file, "octree data hold " + std::to_string(check.count()) +
                               " nodes, the header says size " + std::to_string(h.size));
  if (check.end() < data.size())
    warnings.push_back(InputError::format(
        file, 0, 0,
        std::to_string(data.size() - check.end()) + " bytes after the octree data ignored"));

  // OctoMap reads the checked data: readBinary() is our header parse plus exactly this, but
  // Debian's build of it also writes progress lines to stderr.
  std::istringstream in{std::string(data.substr(0, check.end()))};
  octomap::OcTree tree(h.resolution);
  tree.readBinaryData(in);
  if (!in || tree.size() != h.size) throw InputError(file, "OctoMap could not read the octree");

  Leaves out;
  out.known_lo.fill(std::numeric_limits<std::int64_t>::max());
  out.known_hi.fill(std::numeric_limits<std::int64_t>::min());
  out.occ_lo = out.known_lo;
  out.occ_hi = out.known_hi;
  for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it) {
    const octomap::OcTreeKey key = it.getIndexKey();
    Leaf l{{key[0] - kKeyOffset, key[1] - kKeyOffset, key[2] - kKeyOffset},
           std::int64_t{1} << (kOctoMapDepth - static_cast<int>(it.getDepth())),
           tree.isNodeOccupied(*it)};
    for (int k = 0; k < 3; ++k) {
      out.known_lo[k] = std::min(out.known_lo[k], l.lo[k]);
      out.known_hi[k] = std::max(out.known_hi[k], l.lo[k] + l.span);
      if (l.occupied) {
        out.occ_lo[k] = std::min(out.occ_lo[k], l.lo[k]);
        out.occ_hi[k] = std::max(out.occ_hi[k], l.lo[k] + l.span);
      }
    }
    (l.occupied ? out.occupied : out.free) += 1;
    out.all.push_back(l);
  }
  if (out.all.empty()) throw InputError(file, "the octree has no leaves (no known voxel)");
  return out;
}

// The options' bounds (checked), else the box of the known leaves.
Aabb3 world_bounds(const OctoMapOptions& options, const Leaves& leaves, double res,
                   const std::string& file) {
  Aabb3 bounds;
  if (!options.bounds) {
    for (int k = 0; k < 3; ++k) {
      bounds.min[k] = static_cast<double>(leaves.known_lo[k]) * res;
      bounds.max[k] = static_cast<double>(leaves.known_hi[k]) * res;
    }
    return bounds;
  }
  bounds = *options.bounds;
  // Index arithmetic in doubles must stay exact (and finite) over the bounds.
  const double far = std::ldexp(res, 50);
  for (int k = 0; k < 3; ++k)
    if (!(bounds.min[k] < bounds.max[k]) || !(std::abs(bounds.min[k]) <= far) ||
        !(std::abs(bounds.max[k]) <= far))
      throw InputError(file, "bounds: expected finite min < max on every axis within " +
                                 fmt(far) + " of the origin (2^50 voxels of " + fmt(res) +
                                 "), got [" + fmt(bounds.min[k]) + ", " + fmt(bounds.max[k]) +
                                 "] on axis " + "xyz"[k]);
  return bounds;
}

// The grid's voxel index range [lo, hi), sized in doubles first: huge bounds must not overflow
// the index arithmetic. Empty (lo = hi = 0) when unknown_is_free and nothing is occupied there.
std::pair<std::array<std::int64_t, 3>, std::array<std::int64_t, 3>> grid_range(
    const Aabb3& bounds, const Leaves& leaves, double res, const OctoMapOptions& options,
    const std::string& file) {
  std::array<std::int64_t, 3> lo{}, hi{};
  double voxels = 1.0;
  for (int k = 0; k < 3; ++k) {
    const auto [a, b] = cover_range(bounds.min[k], bounds.max[k], res);
    double ga = a, gb = b;
    if (options.unknown_is_free) {
      if (leaves.occ_lo[k] > leaves.occ_hi[k]) return {};
      ga = std::max(ga, static_cast<double>(leaves.occ_lo[k]));
      gb = std::min(gb, static_cast<double>(leaves.occ_hi[k]));
      if (gb <= ga) return {};
    }
    voxels *= gb - ga;
    if (voxels > static_cast<double>(options.max_voxels)) {
      throw InputError(file, "the world needs a grid of more than " +
                                 std::to_string(options.max_voxels) + " voxels of " + fmt(res) +
                                 " (the limit) over the bounds [" + fmt(bounds.min.x()) + ", " +
                                 fmt(bounds.max.x()) + "] x [" + fmt(bounds.min.y()) + ", " +
                                 fmt(bounds.max.y()) + "] x [" + fmt(bounds.min.z()) + ", " +
                                 fmt(bounds.max.z()) + "]; give smaller map.bounds" +
                                 (options.unknown_is_free ? "" : " or set unknown: free"));
    }
    lo[k] = static_cast<std::int64_t>(ga);
    hi[k] = static_cast<std::int64_t>(gb);
  }
  return {lo, hi};
}

// Grid voxels by leaf state (0 unknown, 1 free, 2 occupied), then 1 blocked / 0 free.
std::vector<std::uint8_t> blocked_cells(const Leaves& leaves, const std::array<std::int64_t, 3>& lo,
                                        const std::array<std::int64_t, 3>& hi,
                                        bool unknown_is_free,
                                        std::array<std::int64_t, 3>& by_state) {
  const std::array<std::int64_t, 3> dims{hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]};
  std::vector<std::uint8_t> cells(static_cast<std::size_t>(dims[0] * dims[1] * dims[2]), 0);
  for (const Leaf& l : leaves.all) {
    std::array<std::int64_t, 3> a{}, b{};
    bool meets = true;
    for (int k = 0; k < 3; ++k) {
      a[k] = std::max(l.lo[k], lo[k]) - lo[k];
      b[k] = std::min(l.lo[k] + l.span, hi[k]) - lo[k];
      meets = meets && a[k] < b[k];
    }
    if (!meets) continue;
    const std::uint8_t v = l.occupied ? 2 : 1;
    for (std::int64_t z = a[2]; z < b[2]; ++z)
      for (std::int64_t y = a[1]; y < b[1]; ++y) {
        std::uint8_t* row = cells.data() + (z * dims[1] + y) * dims[0];
        std::fill(row + a[0], row + b[0], v);
      }
  }
  by_state = {};
  for (std::uint8_t& c : cells) {
    ++by_state[c];
    c = c == 2 || (c == 0 && !unknown_is_free) ? 1 : 0;
  }
  return cells;
}

// The boxes (shifted to absolute voxel indices) as closed meshes grown by res / 2^20.
std::vector<Triangle3> box_meshes(std::vector<VoxelBox>& boxes,
                                  const std::array<std::int64_t, 3>& lo, double res) {
  std::vector<Triangle3> tris;
  tris.reserve(boxes.size() * 12);
  const double grow = std::ldexp(res, -20);
  for (VoxelBox& b : boxes) {
    Vec3 pmin, pmax;
    for (int k = 0; k < 3; ++k) {
      b.lo[k] += lo[k];
      b.hi[k] += lo[k];
      pmin[k] = static_cast<double>(b.lo[k]) * res - grow;
      pmax[k] = static_cast<double>(b.hi[k]) * res + grow;
    }
    box_triangles(tris, pmin, pmax);
  }
  return tris;
}

}  // namespace

OctoMapWorld octomap_to_world(std::string_view bytes, const std::string& file,
                              const OctoMapOptions& options) {
  OctoMapHeader h = parse_octomap_header(bytes, file);
  std::vector<std::string> warnings = std::move(h.warnings);
  const Leaves leaves = read_leaves(bytes.substr(h.data_offset), h, file, warnings);
  const double res = h.resolution;
  const Aabb3 bounds = world_bounds(options, leaves, res, file);
  const auto [lo, hi] = grid_range(bounds, leaves, res, options, file);
  const std::array<std::int64_t, 3> dims{hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]};
  const std::int64_t n = dims[0] * dims[1] * dims[2];
  std::array<std::int64_t, 3> by_state{};  // unknown, free, occupied
  std::vector<std::uint8_t> cells = blocked_cells(leaves, lo, hi, options.unknown_is_free, by_state);
  if (!options.unknown_is_free && 2 * by_state[0] > n)
    warnings.push_back(InputError::format(
        file, 0, 0,
        std::to_string(by_state[0]) + " of the " + std::to_string(n) +
            " voxels within the world bounds are unknown and count as obstacles (unknown: free "
            "treats them as free space)"));
  std::vector<VoxelBox> boxes = merge_voxels(dims, cells);
  std::vector<Triangle3> tris = box_meshes(boxes, lo, res);
  return OctoMapWorld{[&] {
                        try {
                          return World3::create(bounds, std::move(tris), file);
                        } catch (const WorldError& e) {
                          throw InputError(file,
                                           std::string("cannot build the world: ") + e.what());
                        }
                      }(),
                      res,
                      h.size,
                      leaves.occupied,
                      leaves.free,
                      lo,
                      hi,
                      by_state[2],
                      by_state[1],
                      by_state[0],
                      std::move(boxes),
                      std::move(warnings)};
}

OctoMapWorld load_octomap(const std::string& path, const OctoMapOptions& options) {
  return octomap_to_world(maptext::read_file(path, kMaxOctoMapBytes), path, options);
}

}  // namespace ripsnav
