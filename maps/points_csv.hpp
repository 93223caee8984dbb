// Robot positions from CSV. Format:
//   x,y          <- header (2D) or x,y,z (3D); fields may be surrounded by spaces/tabs
//   0.0, 1.5     <- one robot per data row; its id is the 0-based data row number
// Accepted: LF or CRLF line ends, a UTF-8 BOM before the header, a missing final newline, and
// whitespace-only lines anywhere (skipped, they do not get an id). Numbers are parsed strictly:
// the whole field must be a decimal floating-point literal (optional sign), finite, and within
// kMaxAbsCoordinate. Every error is an InputError with the 1-based line (and column for a bad
// field).
#pragma once
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "geometry/types.hpp"

namespace ripsnav {

// Limits against absurd inputs (memory, id overflow, overflowing squared distances downstream).
inline constexpr std::size_t kMaxPointRows = 10'000'000;
inline constexpr double kMaxAbsCoordinate = 1e12;
inline constexpr std::size_t kMaxCsvBytes = std::size_t{1} << 30;  // 1 GiB

// Limits as a config struct so that tests can exercise them on small inputs.
struct PointsCsvLimits {
  std::size_t max_rows = kMaxPointRows;
  double max_abs_coordinate = kMaxAbsCoordinate;
  std::size_t max_bytes = kMaxCsvBytes;
};

struct PointSet {
  int dim = 0;           // 2 or 3, from the header
  std::vector<Vec2> p2;  // filled when dim == 2
  std::vector<Vec3> p3;  // filled when dim == 3
  std::size_t size() const { return dim == 2 ? p2.size() : p3.size(); }
};

// Reads and parses a file; `path` is also the FILE part of error messages.
PointSet read_points_csv(const std::string& path, const PointsCsvLimits& limits = {});

// Parses CSV text (the fuzzing entry point); `file_label` names the input in error messages.
PointSet parse_points_csv(std::string_view text, const std::string& file_label,
                          const PointsCsvLimits& limits = {});

// Strict number parsing shared with option parsers (e.g. --radius). Leading/trailing spaces and
// tabs are ignored; everything else must be one floating-point literal.
enum class NumberStatus : std::uint8_t {
  Ok,
  NotANumber,  // empty, garbage, trailing characters, hex, ...
  NotFinite,   // nan, inf, infinity (any case, any sign)
  OutOfRange,  // overflows or underflows a double (1e400, 1e-400)
};
struct ParsedNumber {
  NumberStatus status = NumberStatus::NotANumber;
  double value = 0.0;  // meaningful only when status == Ok
  bool ok() const { return status == NumberStatus::Ok; }
};
ParsedNumber parse_number(std::string_view field);

}  // namespace ripsnav
