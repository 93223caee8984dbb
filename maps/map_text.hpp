// Internal helpers shared by the map loaders (MovingAI, ROS, meshes, world.json): file reading
// with a size limit, line splitting and strict token parsing. Not a public API.
#pragma once
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace ripsnav::maptext {

inline constexpr std::size_t kMaxInputBytes = std::size_t{1} << 30;  // 1 GiB

// Whole file as bytes; InputError(path, ...) when it cannot be read or exceeds max_bytes.
std::string read_file(const std::string& path, std::size_t max_bytes = kMaxInputBytes);

// Splits on '\n'; a trailing '\r' is removed from each line. Line numbers are 1-based.
struct Line {
  int number = 0;
  std::string_view text;
};
std::vector<Line> split_lines(std::string_view text);

// Whitespace (space, tab, \r, \v, \f) separated token with its 1-based column.
struct Token {
  std::string_view text;
  int col = 0;
};
std::vector<Token> tokens(std::string_view line);

// Strict parsing of one whole token: optional sign, decimal literal, finite.
std::optional<double> parse_double(std::string_view s);
// Optional sign and decimal digits only; nullopt on overflow of int64.
std::optional<std::int64_t> parse_int(std::string_view s);

// "'abc'" with non-printable bytes escaped and long input cut, for error messages.
std::string quote(std::string_view s);

// 1-based line and column of byte offset `pos` in `text`.
std::pair<int, int> line_col(std::string_view text, std::size_t pos);

bool iequals_suffix(std::string_view s, std::string_view suffix);

// `text` without a leading UTF-8 byte-order mark (EF BB BF), which some exporters write.
inline std::string_view skip_bom(std::string_view text) {
  return text.substr(0, 3) == "\xEF\xBB\xBF" ? text.substr(3) : text;
}

}  // namespace ripsnav::maptext
