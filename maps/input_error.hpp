// The one user-input error type of ripsnav: every parser (CSV, YAML, CLI options) throws it, and
// the CLI turns it into exactly one stderr line and exit code 2.
//
// Location convention: `file` is the input's name as the user gave it (a path, or for command-line
// options the option name, e.g. "--delta"); `line` and `col` are 1-based, 0 when unknown or not
// applicable. `message` says what was expected, e.g. "expected a number for x, got 'abc'".
#pragma once
#include <stdexcept>
#include <string>
#include <utility>

namespace ripsnav {

struct InputError : std::runtime_error {
  InputError(std::string file_, int line_, int col_, std::string message_)
      : std::runtime_error(format(file_, line_, col_, message_)),
        file(std::move(file_)),
        line(line_),
        col(col_),
        message(std::move(message_)) {}
  InputError(std::string file_, int line_, std::string message_)
      : InputError(std::move(file_), line_, 0, std::move(message_)) {}
  InputError(std::string file_, std::string message_)
      : InputError(std::move(file_), 0, 0, std::move(message_)) {}

  std::string file;
  int line = 0;
  int col = 0;
  std::string message;

  // "FILE:LINE:COL: message", "FILE:LINE: message" or "FILE: message". A column without a line
  // is not meaningful and is dropped.
  static std::string format(const std::string& file, int line, int col, const std::string& msg) {
    std::string out = file;
    if (line > 0) {
      out += ':' + std::to_string(line);
      if (col > 0) out += ':' + std::to_string(col);
    }
    out += ": ";
    out += msg;
    return out;
  }
};

}  // namespace ripsnav
