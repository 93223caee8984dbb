#include "maps/ros_map.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <set>
#include <utility>

#include "maps/input_error.hpp"
#include "maps/map_text.hpp"
#include "maps/rect_merge.hpp"

namespace ripsnav {
namespace {

using maptext::quote;

constexpr std::size_t kMaxYamlBytes = std::size_t{1} << 20;

int line_of(const YAML::Node& n) { return n.Mark().line + 1; }
int col_of(const YAML::Node& n) { return n.Mark().column + 1; }

struct YamlCtx {
  const std::string& file;
  [[noreturn]] void fail(const YAML::Node& at, const std::string& msg) const {
    throw InputError(file, line_of(at), col_of(at), msg);
  }
  std::string scalar(const YAML::Node& n, const std::string& key) const {
    if (!n.IsScalar()) fail(n, "expected a scalar value for '" + key + "'");
    return n.Scalar();
  }
  double number(const YAML::Node& n, const std::string& key) const {
    const std::string s = scalar(n, key);
    const auto v = maptext::parse_double(s);
    if (!v) fail(n, "expected a finite number for '" + key + "', got " + quote(s));
    return *v;
  }
  bool flag(const YAML::Node& n, const std::string& key) const {
    const std::string s = scalar(n, key);
    if (const auto i = maptext::parse_int(s)) return *i != 0;  // nav2 reads an int first
    if (s == "true" || s == "True" || s == "TRUE") return true;
    if (s == "false" || s == "False" || s == "FALSE") return false;
    fail(n, "expected 0, 1, true or false for '" + key + "', got " + quote(s));
  }
};

RosMapMode parse_mode(const YamlCtx& y, const YAML::Node& n) {
  const std::string s = y.scalar(n, "mode");
  if (s == "trinary") return RosMapMode::Trinary;
  if (s == "scale") return RosMapMode::Scale;
  if (s == "raw") return RosMapMode::Raw;
  y.fail(n, "expected mode 'trinary', 'scale' or 'raw', got " + quote(s));
}

std::string resolve(const std::string& base_dir, const std::string& image) {
  const std::filesystem::path p(image);
  if (p.is_absolute() || base_dir.empty()) return image;
  return (std::filesystem::path(base_dir) / p).string();
}

std::string format_double(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

}  // namespace

RosMapMeta parse_ros_map_yaml(std::string_view text, const std::string& file,
                              const std::string& base_dir, std::vector<std::string>* warnings) {
  text = maptext::skip_bom(text);
  YAML::Node doc;
  try {
    doc = YAML::Load(std::string(text));
  } catch (const YAML::Exception& e) {
    throw InputError(file, e.mark.line + 1, e.mark.column + 1, "invalid YAML: " + e.msg);
  }
  if (!doc.IsMap()) {
    throw InputError(file, doc.IsDefined() && !doc.IsNull() ? line_of(doc) : 1,
                     "expected a YAML mapping with the keys image, resolution, origin, negate, "
                     "occupied_thresh, free_thresh (and optionally mode)");
  }
  const YamlCtx y{file};
  RosMapMeta m;
  std::set<std::string> seen;
  bool have_occ = false, have_free = false;
  YAML::Node occ_node, free_node;
  for (const auto& kv : doc) {
    if (!kv.first.IsScalar()) y.fail(kv.first, "expected a plain key");
    const std::string key = kv.first.Scalar();
    const YAML::Node& v = kv.second;
    if (!seen.insert(key).second) y.fail(kv.first, "duplicate key '" + key + "'");
    if (key == "image") {
      m.image = y.scalar(v, key);
      if (m.image.empty()) y.fail(v, "expected a non-empty image file name");
      m.image_line = line_of(v);
    } else if (key == "resolution") {
      m.resolution = y.number(v, key);
      if (!(m.resolution > 0) || m.resolution > 1e6)
        y.fail(v, "expected a resolution in (0, 1e6], got " + format_double(m.resolution));
    } else if (key == "origin") {
      if (!v.IsSequence() || v.size() != 3)
        y.fail(v, "expected origin as a list of 3 numbers [x, y, yaw]");
      const double x = y.number(v[0], key), yy = y.number(v[1], key), yaw = y.number(v[2], key);
      if (std::abs(x) > kMaxAbsWorldCoordinate || std::abs(yy) > kMaxAbsWorldCoordinate)
        y.fail(v, "origin coordinates must be at most 1e12 in magnitude");
      m.origin = Vec2(x, yy);
      m.yaw = yaw;
      m.origin_line = line_of(v);
    } else if (key == "negate") {
      m.negate = y.flag(v, key);
    } else if (key == "occupied_thresh") {
      m.occupied_thresh = y.number(v, key);
      have_occ = true;
      occ_node = v;
    } else if (key == "free_thresh") {
      m.free_thresh = y.number(v, key);
      have_free = true;
      free_node = v;
    } else if (key == "mode") {
      m.mode = parse_mode(y, v);
    } else if (warnings) {
      warnings->push_back(
          InputError::format(file, line_of(kv.first), 0, "unknown key '" + key + "' ignored"));
    }
  }
  for (const char* k :
       {"image", "resolution", "origin", "negate", "occupied_thresh", "free_thresh"}) {
    if (!seen.count(k)) throw InputError(file, std::string("missing required key '") + k + "'");
  }
  if (have_occ && !(m.occupied_thresh >= 0 && m.occupied_thresh <= 1))
    y.fail(occ_node, "expected occupied_thresh in [0, 1], got " + format_double(m.occupied_thresh));
  if (have_free && !(m.free_thresh >= 0 && m.free_thresh <= 1))
    y.fail(free_node, "expected free_thresh in [0, 1], got " + format_double(m.free_thresh));
  if (!(m.free_thresh < m.occupied_thresh))
    y.fail(free_node, "expected free_thresh < occupied_thresh, got " +
                          format_double(m.free_thresh) + " >= " + format_double(m.occupied_thresh));
  m.image_path = resolve(base_dir, m.image);
  return m;
}

// ---------------------------------------------------------------------------------------------
// PGM

namespace {

struct PgmReader {
  std::string_view b;
  const std::string& file;
  std::size_t pos = 0;
  int line = 1;

  static bool space(char c) {
    return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\v' || c == '\f';
  }
  void skip_space_and_comments() {
    while (pos < b.size()) {
      if (b[pos] == '#') {
        while (pos < b.size() && b[pos] != '\n') ++pos;
      } else if (space(b[pos])) {
        if (b[pos] == '\n') ++line;
        ++pos;
      } else {
        break;
      }
    }
  }
  // Unsigned decimal integer; `what` names it in errors.
  long long integer(const char* what) {
    skip_space_and_comments();
    if (pos >= b.size())
      throw InputError(file, line, std::string("truncated PGM: expected ") + what);
    const std::size_t start = pos;
    long long v = 0;
    while (pos < b.size() && b[pos] >= '0' && b[pos] <= '9') {
      v = v * 10 + (b[pos] - '0');
      if (v > 1'000'000'000) throw InputError(file, line, std::string(what) + " is too large");
      ++pos;
    }
    if (pos == start || (pos < b.size() && !space(b[pos]) && b[pos] != '#')) {
      throw InputError(file, line,
                       std::string("expected ") + what + ", got " + quote(b.substr(start, 8)));
    }
    return v;
  }
};

}  // namespace

GrayImage parse_pgm(std::string_view bytes, const std::string& file) {
  if (bytes.substr(0, 8) == "\x89PNG\r\n\x1a\n")
    throw InputError(file, 1, "PNG images are not supported: convert the map image to PGM");
  if (bytes.size() < 2 || bytes[0] != 'P' || (bytes[1] != '5' && bytes[1] != '2') ||
      (bytes.size() > 2 && !PgmReader::space(bytes[2]) && bytes[2] != '#')) {
    throw InputError(file, 1, "not a PGM image: expected the magic number 'P5' or 'P2'");
  }
  const bool binary = bytes[1] == '5';
  PgmReader r{bytes, file, 2};
  GrayImage img;
  const long long w = r.integer("image width");
  const long long h = r.integer("image height");
  const int dims_line = r.line;
  const long long maxval = r.integer("maxval");
  if (w < 1 || h < 1 || w > kMaxGridSide || h > kMaxGridSide || w * h > kMaxGridCells) {
    throw InputError(file, dims_line,
                     "image of " + std::to_string(w) + "x" + std::to_string(h) +
                         " pixels is outside the limits (1.." + std::to_string(kMaxGridSide) +
                         " per side, " + std::to_string(kMaxGridCells) + " pixels)");
  }
  if (maxval < 1 || maxval > 65535)
    throw InputError(file, r.line, "expected maxval in 1..65535, got " + std::to_string(maxval));
  img.width = static_cast<int>(w);
  img.height = static_cast<int>(h);
  img.maxval = static_cast<int>(maxval);
  const std::size_t n = static_cast<std::size_t>(w * h);
  if (binary) {
    if (r.pos >= bytes.size()) throw InputError(file, r.line, "truncated PGM: no pixel data");
    ++r.pos;  // the single whitespace byte after maxval
    const std::size_t bpp = maxval < 256 ? 1 : 2;
    const std::size_t have = bytes.size() - r.pos;
    if (have < n * bpp) {
      throw InputError(file, "truncated PGM: expected " + std::to_string(n * bpp) +
                                 " bytes of pixel data, found " + std::to_string(have));
    }
    img.pixels.resize(n);
    const auto* p = reinterpret_cast<const unsigned char*>(bytes.data() + r.pos);
    for (std::size_t i = 0; i < n; ++i) {
      const unsigned v = bpp == 1 ? p[i] : (unsigned{p[2 * i]} << 8) | p[2 * i + 1];
      if (v > static_cast<unsigned>(maxval)) {
        throw InputError(file, "pixel at row " + std::to_string(i / w) + ", column " +
                                   std::to_string(i % w) + " has value " + std::to_string(v) +
                                   " > maxval " + std::to_string(maxval));
      }
      img.pixels[i] = static_cast<std::uint16_t>(v);
    }
  } else {
    img.pixels.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      r.skip_space_and_comments();
      if (r.pos >= bytes.size()) {
        throw InputError(file, r.line,
                         "truncated PGM: expected " + std::to_string(n) + " pixel values, found " +
                             std::to_string(i));
      }
      const long long v = r.integer("a pixel value");
      if (v > maxval) {
        throw InputError(
            file, r.line,
            "pixel value " + std::to_string(v) + " > maxval " + std::to_string(maxval));
      }
      img.pixels[i] = static_cast<std::uint16_t>(v);
    }
  }
  return img;
}

GrayImage read_pgm(const std::string& path) { return parse_pgm(maptext::read_file(path), path); }

OccupancyGrid decode_occupancy(const GrayImage& img, const RosMapMeta& m) {
  OccupancyGrid g;
  g.width = img.width;
  g.height = img.height;
  g.resolution = m.resolution;
  g.origin = m.origin;
  g.yaw = m.yaw;
  g.data.resize(img.pixels.size());
  const double maxval = img.maxval;
  for (int row = 0; row < img.height; ++row) {
    for (int x = 0; x < img.width; ++x) {
      const double shade = img.pixels[static_cast<std::size_t>(row) * img.width + x] / maxval;
      const double occ = m.negate ? shade : 1.0 - shade;
      std::int8_t cell = kCellUnknown;
      if (m.mode == RosMapMode::Raw) {
        const double v = std::round(shade * 255);
        if (v >= 0 && v <= 100) cell = static_cast<std::int8_t>(v);
      } else if (m.occupied_thresh < occ) {
        cell = kCellOccupied;
      } else if (occ < m.free_thresh) {
        cell = kCellFree;
      } else if (m.mode == RosMapMode::Scale) {
        const double t = (occ - m.free_thresh) / (m.occupied_thresh - m.free_thresh);
        cell = static_cast<std::int8_t>(std::rint(t * 100.0));
      }
      g.data[static_cast<std::size_t>(img.height - 1 - row) * img.width + x] = cell;
    }
  }
  return g;
}

RosMap load_ros_map(const std::string& yaml_path, const RosMapOptions& options) {
  RosMap map;
  map.yaml_path = yaml_path;
  const std::string text = maptext::read_file(yaml_path, kMaxYamlBytes);
  const std::string dir = std::filesystem::path(yaml_path).parent_path().string();
  map.meta = parse_ros_map_yaml(text, yaml_path, dir, &map.warnings);
  if (options.image_override) map.meta.image_path = *options.image_override;
  std::string bytes;
  try {
    bytes = maptext::read_file(map.meta.image_path);
  } catch (const InputError& e) {
    if (options.image_override) throw;
    throw InputError(yaml_path, map.meta.image_line,
                     "cannot read image '" + map.meta.image_path + "': " + e.message);
  }
  const GrayImage img = parse_pgm(bytes, map.meta.image_path);
  map.grid = decode_occupancy(img, map.meta);
  return map;
}

RosWorld ros_map_to_world(const RosMap& map, const RosMapOptions& options) {
  if (options.obstacle_min < 1 || options.obstacle_min > 100)
    throw InputError(map.yaml_path, "obstacle threshold must be in 1..100");
  if (map.grid.yaw != 0.0) {
    throw InputError(map.yaml_path, map.meta.origin_line,
                     "origin yaw " + format_double(map.grid.yaw) +
                         " is not supported: expected yaw 0 (a rotated map does not fit an "
                         "axis-aligned world)");
  }
  const OccupancyGrid& g = map.grid;
  std::vector<std::uint8_t> cells(g.data.size());
  for (std::size_t i = 0; i < g.data.size(); ++i) {
    const int v = g.data[i];
    cells[i] = v == kCellUnknown ? !options.unknown_is_free : v >= options.obstacle_min;
  }
  try {
    GridWorld gw = grid_to_world(g.width, g.height, cells, g.origin, g.resolution, map.yaml_path);
    return {std::move(gw.world), gw.rectangles, gw.blocked_cells};
  } catch (const WorldError& e) {
    throw InputError(map.yaml_path, std::string("cannot build the world: ") + e.what());
  }
}

}  // namespace ripsnav
