#include "cli/json_out.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>

#include "geometry/assert.hpp"

namespace ripsnav::cli {

void JsonWriter::before_value() {
  if (after_key_) {
    after_key_ = false;
    return;
  }
  RIPSNAV_ASSERT(is_object_.empty() || !is_object_.back(), "object member without a key");
  RIPSNAV_ASSERT(!is_object_.empty() || out_.empty(), "more than one top-level value");
  if (!first_) out_ += ',';
  first_ = false;
}

JsonWriter& JsonWriter::begin_object() {
  before_value();
  out_ += '{';
  is_object_.push_back(true);
  first_ = true;
  return *this;
}

JsonWriter& JsonWriter::end_object() {
  RIPSNAV_ASSERT(!is_object_.empty() && is_object_.back() && !after_key_, "unbalanced object");
  is_object_.pop_back();
  out_ += '}';
  first_ = false;
  return *this;
}

JsonWriter& JsonWriter::begin_array() {
  before_value();
  out_ += '[';
  is_object_.push_back(false);
  first_ = true;
  return *this;
}

JsonWriter& JsonWriter::end_array() {
  RIPSNAV_ASSERT(!is_object_.empty() && !is_object_.back(), "unbalanced array");
  is_object_.pop_back();
  out_ += ']';
  first_ = false;
  return *this;
}

JsonWriter& JsonWriter::key(std::string_view k) {
  RIPSNAV_ASSERT(!is_object_.empty() && is_object_.back() && !after_key_, "key outside object");
  if (!first_) out_ += ',';
  first_ = false;
  write_string(k);
  out_ += ':';
  after_key_ = true;
  return *this;
}

JsonWriter& JsonWriter::value(double v) {
  before_value();
  out_ += format_double(v);
  return *this;
}

JsonWriter& JsonWriter::value(int v) {
  before_value();
  char buf[16];
  const auto res = std::to_chars(buf, buf + sizeof buf, v);
  out_.append(buf, res.ptr);
  return *this;
}

JsonWriter& JsonWriter::value(std::string_view s) {
  before_value();
  write_string(s);
  return *this;
}

void JsonWriter::write_string(std::string_view s) {
  out_ += '"';
  for (const char ch : s) {
    const unsigned char c = static_cast<unsigned char>(ch);
    if (c == '"' || c == '\\') {
      out_ += '\\';
      out_ += ch;
    } else if (c < 0x20) {
      char esc[8];
      std::snprintf(esc, sizeof esc, "\\u%04x", c);
      out_ += esc;
    } else {
      out_ += ch;
    }
  }
  out_ += '"';
}

JsonWriter& JsonWriter::null() {
  before_value();
  out_ += "null";
  return *this;
}

const std::string& JsonWriter::str() const {
  RIPSNAV_ASSERT(is_object_.empty() && !out_.empty(), "document not finished");
  return out_;
}

}  // namespace ripsnav::cli
