// Minimal streaming JSON writer for CLI output. Doubles are written with 17 significant digits
// (std::to_chars, locale independent), so every value parses back to the identical double, and
// always look like floating point ("10.0", not "10"), so integral-valued doubles are printed the
// same way as every other double.
#pragma once
#include <string>
#include <string_view>
#include <vector>

#include "coordination/mission/run_folder.hpp"  // format_double

namespace ripsnav::cli {

// Compact output; the caller is responsible for well-formed nesting (checked by RIPSNAV_ASSERT).
class JsonWriter {
 public:
  JsonWriter& begin_object();
  JsonWriter& end_object();
  JsonWriter& begin_array();
  JsonWriter& end_array();
  JsonWriter& key(std::string_view k);
  JsonWriter& value(double v);
  JsonWriter& value(int v);
  JsonWriter& value(std::string_view s);
  JsonWriter& null();

  // Writes `n` doubles as an array [a, b, ...].
  template <class Vec>
  JsonWriter& point(const Vec& p) {
    begin_array();
    for (int i = 0; i < static_cast<int>(p.size()); ++i) value(static_cast<double>(p[i]));
    return end_array();
  }
  // Writes a list of ints as an array.
  template <class Ints>
  JsonWriter& ints(const Ints& xs) {
    begin_array();
    for (int x : xs) value(x);
    return end_array();
  }

  // The finished document (all scopes closed).
  const std::string& str() const;

 private:
  void before_value();
  void write_string(std::string_view s);

  std::string out_;
  // One entry per open scope, true for objects; first_: nothing written yet in the current scope.
  std::vector<bool> is_object_;
  bool first_ = true;
  bool after_key_ = false;
};

}  // namespace ripsnav::cli
