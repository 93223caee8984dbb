#include "maps/movingai.hpp"

#include <cmath>
#include <optional>
#include <utility>

#include "maps/input_error.hpp"
#include "maps/map_text.hpp"
#include "maps/rect_merge.hpp"

namespace ripsnav {
namespace {

using maptext::Line;
using maptext::quote;

// 0 free, 1 blocked, -1 not a map character.
int cell_value(char c) {
  switch (c) {
    case '.':
    case 'G':
    case 'S':
      return 0;
    case '@':
    case 'O':
    case 'T':
    case 'W':
      return 1;
    default:
      return -1;
  }
}

std::string describe_char(char c) { return quote(std::string_view(&c, 1)); }

struct Header {
  std::optional<int> height, width;
  int height_line = 0, width_line = 0;
  std::size_t first_row = 0;  // index into lines of the first map row
};

int parse_size(const std::string& file, const Line& line, const maptext::Token& value,
               const char* what) {
  const auto v = maptext::parse_int(value.text);
  if (!v) {
    throw InputError(file, line.number, value.col,
                     std::string("expected an integer ") + what + ", got " + quote(value.text));
  }
  if (*v < 1 || *v > kMaxGridSide) {
    throw InputError(file, line.number, value.col,
                     std::string("expected ") + what + " between 1 and " +
                         std::to_string(kMaxGridSide) + ", got " + std::to_string(*v));
  }
  return static_cast<int>(*v);
}

Header parse_header(const std::string& file, const std::vector<Line>& lines) {
  Header h;
  bool seen_type = false;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    const Line& line = lines[i];
    const auto tok = maptext::tokens(line.text);
    if (tok.empty()) continue;
    const std::string_view key = tok[0].text;
    if (key == "map" && tok.size() == 1) {
      if (!h.height) throw InputError(file, line.number, "expected a 'height H' line before 'map'");
      if (!h.width) throw InputError(file, line.number, "expected a 'width W' line before 'map'");
      if (std::int64_t{*h.height} * *h.width > kMaxGridCells) {
        throw InputError(file, h.height_line,
                         "map of " + std::to_string(*h.width) + "x" + std::to_string(*h.height) +
                             " cells exceeds the limit of " + std::to_string(kMaxGridCells) +
                             " cells");
      }
      h.first_row = i + 1;
      return h;
    }
    if (tok.size() != 2 || (key != "type" && key != "height" && key != "width")) {
      throw InputError(
          file, line.number, tok[0].col,
          "expected 'type octile', 'height H', 'width W' or 'map', got " + quote(line.text));
    }
    if (key == "type") {
      if (seen_type || h.height || h.width)
        throw InputError(file, line.number, tok[0].col, "'type' must be the first line, once");
      if (tok[1].text != "octile")
        throw InputError(file, line.number, tok[1].col,
                         "expected map type 'octile', got " + quote(tok[1].text));
      seen_type = true;
    } else if (key == "height") {
      if (h.height) throw InputError(file, line.number, tok[0].col, "duplicate 'height' line");
      h.height = parse_size(file, line, tok[1], "height");
      h.height_line = line.number;
    } else {
      if (h.width) throw InputError(file, line.number, tok[0].col, "duplicate 'width' line");
      h.width = parse_size(file, line, tok[1], "width");
      h.width_line = line.number;
    }
  }
  const int end_line = lines.empty() ? 1 : lines.back().number + 1;
  throw InputError(file, end_line,
                   lines.empty() ? "empty file: expected a MovingAI header ('type octile', "
                                   "'height H', 'width W', 'map')"
                                 : "file ends before the 'map' line");
}

}  // namespace

MovingAiGrid parse_movingai_grid(std::string_view text, const std::string& file) {
  if (text.size() > maptext::kMaxInputBytes) throw InputError(file, "file too large");
  text = maptext::skip_bom(text);
  const std::vector<Line> lines = maptext::split_lines(text);
  const Header h = parse_header(file, lines);
  MovingAiGrid g;
  g.width = *h.width;
  g.height = *h.height;
  g.blocked.assign(static_cast<std::size_t>(g.width) * g.height, 0);
  for (int row = 0; row < g.height; ++row) {
    const std::size_t li = h.first_row + row;
    if (li >= lines.size()) {
      const int at = lines.empty() ? 1 : lines.back().number + 1;
      throw InputError(file, at,
                       "truncated map: expected " + std::to_string(g.height) + " rows, found " +
                           std::to_string(row));
    }
    const Line& line = lines[li];
    const std::size_t len = line.text.size();
    for (std::size_t col = 0; col < len && col < static_cast<std::size_t>(g.width); ++col) {
      const int v = cell_value(line.text[col]);
      if (v < 0) {
        throw InputError(file, line.number, static_cast<int>(col) + 1,
                         "expected a map cell ('.', 'G', 'S' free; '@', 'O', 'T', 'W' blocked), "
                         "got " +
                             describe_char(line.text[col]));
      }
      g.blocked[static_cast<std::size_t>(row) * g.width + col] = static_cast<std::uint8_t>(v);
    }
    if (len != static_cast<std::size_t>(g.width)) {
      throw InputError(
          file, line.number, static_cast<int>(std::min<std::size_t>(len, g.width)) + 1,
          "expected a row of " + std::to_string(g.width) + " cells, got " + std::to_string(len));
    }
  }
  for (std::size_t li = h.first_row + g.height; li < lines.size(); ++li) {
    if (!maptext::tokens(lines[li].text).empty()) {
      throw InputError(file, lines[li].number,
                       "expected " + std::to_string(g.height) + " map rows (height), found more");
    }
  }
  return g;
}

MovingAiMap parse_movingai(std::string_view text, const std::string& file,
                           const MovingAiOptions& options) {
  if (!(std::isfinite(options.resolution) && options.resolution > 0))
    throw InputError(file, "resolution must be a positive finite number");
  MovingAiGrid g = parse_movingai_grid(text, file);
  // World cells are y-up: map row r becomes grid row H-1-r.
  std::vector<std::uint8_t> cells(g.blocked.size());
  for (int row = 0; row < g.height; ++row)
    for (int col = 0; col < g.width; ++col)
      cells[static_cast<std::size_t>(g.height - 1 - row) * g.width + col] = g.is_blocked(col, row);
  try {
    GridWorld gw =
        grid_to_world(g.width, g.height, cells, options.origin, options.resolution, file);
    return {std::move(g), std::move(gw.world), gw.rectangles, gw.blocked_cells, {}};
  } catch (const WorldError& e) {
    throw InputError(file, std::string("cannot build the world: ") + e.what());
  }
}

MovingAiMap load_movingai(const std::string& path, const MovingAiOptions& options) {
  return parse_movingai(maptext::read_file(path), path, options);
}

}  // namespace ripsnav
