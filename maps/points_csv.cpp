#include "maps/points_csv.hpp"

#include <array>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <system_error>

#include "maps/input_error.hpp"
#include "maps/map_text.hpp"

namespace ripsnav {
namespace {

bool is_blank(char c) { return c == ' ' || c == '\t' || c == '\r'; }

std::string_view trim(std::string_view s) {
  while (!s.empty() && is_blank(s.front())) s.remove_prefix(1);
  while (!s.empty() && is_blank(s.back())) s.remove_suffix(1);
  return s;
}

// Offset of the first non-blank character (or s.size()).
std::size_t lead_blanks(std::string_view s) {
  std::size_t i = 0;
  while (i < s.size() && is_blank(s[i])) ++i;
  return i;
}

// Echo of user text inside a one-line message: quoted, printable ASCII only, truncated.
std::string echo(std::string_view s) {
  constexpr std::size_t kMax = 40;
  std::string out = "'";
  for (std::size_t i = 0; i < s.size() && i < kMax; ++i) {
    const unsigned char c = static_cast<unsigned char>(s[i]);
    out += (c >= 0x20 && c < 0x7f) ? static_cast<char>(c) : '?';
  }
  if (s.size() > kMax) out += "...";
  return out + "'";
}

// Splits a line on ',' (no quoting in this format). Fields keep their surrounding blanks.
std::vector<std::string_view> split_fields(std::string_view line) {
  std::vector<std::string_view> out;
  std::size_t start = 0;
  for (;;) {
    const std::size_t comma = line.find(',', start);
    if (comma == std::string_view::npos) {
      out.push_back(line.substr(start));
      return out;
    }
    out.push_back(line.substr(start, comma - start));
    start = comma + 1;
  }
}

constexpr std::array<const char*, 3> kAxis = {"x", "y", "z"};

// Returns the dimension for a valid header, 0 otherwise.
int header_dim(std::string_view line) {
  const auto fields = split_fields(line);
  if (fields.size() != 2 && fields.size() != 3) return 0;
  for (std::size_t i = 0; i < fields.size(); ++i) {
    if (trim(fields[i]) != kAxis[i]) return 0;
  }
  return static_cast<int>(fields.size());
}

std::string format_g(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

std::string too_large(std::size_t max_bytes) {
  return "file too large; expected at most " + std::to_string(max_bytes) + " bytes";
}

// Parses one data row into coords[0..dim); throws on any problem.
void parse_row(std::string_view line, int dim, double max_abs, const std::string& file, int line_no,
               std::array<double, 3>& coords) {
  const auto fields = split_fields(line);
  if (static_cast<int>(fields.size()) != dim) {
    throw InputError(file, line_no,
                     "expected " + std::to_string(dim) + " comma-separated fields (" +
                         (dim == 2 ? "x,y" : "x,y,z") + "), got " + std::to_string(fields.size()));
  }
  std::size_t offset = 0;  // of the current field within the line
  for (int k = 0; k < dim; ++k) {
    const std::string_view f = fields[k];
    const int col = static_cast<int>(offset + lead_blanks(f)) + 1;
    const ParsedNumber n = parse_number(f);
    const std::string axis = kAxis[k];
    switch (n.status) {
      case NumberStatus::Ok:
        break;
      case NumberStatus::NotANumber:
        throw InputError(file, line_no, col,
                         "expected a number for " + axis + ", got " + echo(trim(f)));
      case NumberStatus::NotFinite:
        throw InputError(file, line_no, col,
                         "expected a finite number for " + axis + ", got " + echo(trim(f)));
      case NumberStatus::OutOfRange:  // overflow or underflow of a double
        throw InputError(
            file, line_no, col,
            "expected a number representable as a double for " + axis + ", got " + echo(trim(f)));
    }
    if (std::fabs(n.value) > max_abs) {
      throw InputError(file, line_no, col,
                       "expected a number with magnitude at most " + format_g(max_abs) + " for " +
                           axis + ", got " + echo(trim(f)));
    }
    coords[k] = n.value;
    offset += f.size() + 1;
  }
}

}  // namespace

ParsedNumber parse_number(std::string_view field) {
  std::string_view s = trim(field);
  // std::from_chars takes '-' but not '+'; accept one explicit '+' (but not "+-1").
  if (!s.empty() && s.front() == '+') {
    s.remove_prefix(1);
    if (!s.empty() && s.front() == '-') return {NumberStatus::NotANumber};
  }
  if (s.empty()) return {NumberStatus::NotANumber};
  double v = 0.0;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (end != s.data() + s.size()) return {NumberStatus::NotANumber};
  if (ec == std::errc::result_out_of_range) return {NumberStatus::OutOfRange};
  if (ec != std::errc{}) return {NumberStatus::NotANumber};
  if (!std::isfinite(v)) return {NumberStatus::NotFinite};
  return {NumberStatus::Ok, v};
}

PointSet parse_points_csv(std::string_view text, const std::string& file,
                          const PointsCsvLimits& limits) {
  text = maptext::skip_bom(text);
  if (text.size() > limits.max_bytes) throw InputError(file, too_large(limits.max_bytes));
  PointSet ps;
  int line_no = 0;
  int header_line = 0;
  std::size_t pos = 0;
  std::array<double, 3> c{};
  while (pos < text.size()) {
    std::size_t nl = text.find('\n', pos);
    if (nl == std::string_view::npos) nl = text.size();
    const std::string_view line = text.substr(pos, nl - pos);
    pos = nl + 1;
    ++line_no;
    if (trim(line).empty()) continue;
    if (ps.dim == 0) {
      ps.dim = header_dim(line);
      if (ps.dim == 0) {
        throw InputError(file, line_no,
                         "expected the header 'x,y' (2D) or 'x,y,z' (3D), got " + echo(line));
      }
      header_line = line_no;
      continue;
    }
    if (ps.size() >= limits.max_rows) {
      throw InputError(file, line_no,
                       "too many data rows; expected at most " + std::to_string(limits.max_rows));
    }
    parse_row(line, ps.dim, limits.max_abs_coordinate, file, line_no, c);
    if (ps.dim == 2) {
      ps.p2.emplace_back(c[0], c[1]);
    } else {
      ps.p3.emplace_back(c[0], c[1], c[2]);
    }
  }
  if (ps.dim == 0) {
    throw InputError(file, 1, "empty file; expected the header 'x,y' (2D) or 'x,y,z' (3D)");
  }
  if (ps.size() == 0) {
    throw InputError(file, header_line + 1, "expected at least one data row after the header");
  }
  return ps;
}

PointSet read_points_csv(const std::string& path, const PointsCsvLimits& limits) {
  errno = 0;
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> f(std::fopen(path.c_str(), "rb"), &std::fclose);
  if (!f) throw InputError(path, std::string("cannot open file: ") + std::strerror(errno));
  // Read in chunks (works for pipes too) and stop early on oversized inputs.
  std::string text;
  char buf[1 << 16];
  for (;;) {
    const std::size_t n = std::fread(buf, 1, sizeof buf, f.get());
    text.append(buf, n);
    if (text.size() > limits.max_bytes) throw InputError(path, too_large(limits.max_bytes));
    if (n < sizeof buf) break;
  }
  if (std::ferror(f.get())) {
    throw InputError(path, std::string("cannot read file: ") + std::strerror(errno));
  }
  return parse_points_csv(text, path, limits);
}

}  // namespace ripsnav
