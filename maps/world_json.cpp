#include "maps/world_json.hpp"

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <nlohmann/json.hpp>
#include <set>
#include <utility>
#include <vector>

#include "maps/input_error.hpp"
#include "maps/map_text.hpp"

namespace ripsnav {
namespace {

using nlohmann::json;

// ---------------------------------------------------------------------------------------------
// Writer

void put_number(std::string& out, double v) {
  if (v == 0 && std::signbit(v)) {
    out += "-0.0";  // "-0" would read back as the integer 0
    return;
  }
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, r.ptr);
}

template <int D>
void put_point(std::string& out, const Vec<D>& p) {
  out += '[';
  for (int i = 0; i < D; ++i) {
    if (i) out += ", ";
    put_number(out, p[i]);
  }
  out += ']';
}

void put_ring(std::string& out, const std::vector<Vec2>& ring) {
  out += '[';
  for (std::size_t i = 0; i < ring.size(); ++i) {
    if (i) out += ", ";
    put_point<2>(out, ring[i]);
  }
  out += ']';
}

template <int D>
void put_header(std::string& out, const Aabb<D>& b) {
  out += "{\n  \"schema\": 1,\n  \"dim\": ";
  out += D == 2 ? "2" : "3";
  out += ",\n  \"bounds\": {\"min\": ";
  put_point<D>(out, b.min);
  out += ", \"max\": ";
  put_point<D>(out, b.max);
  out += "},\n";
}

std::string json_string(const std::string& s) {
  return json(s).dump(-1, ' ', false, json::error_handler_t::replace);
}

void write_text(const std::string& path, const std::string& text) {
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> f(std::fopen(path.c_str(), "wb"), &std::fclose);
  if (!f) throw InputError(path, std::string("cannot write file: ") + std::strerror(errno));
  if (std::fwrite(text.data(), 1, text.size(), f.get()) != text.size() || std::fflush(f.get()))
    throw InputError(path, std::string("cannot write file: ") + std::strerror(errno));
}

// ---------------------------------------------------------------------------------------------
// Reader: locations. A path is a sequence of object keys and array indices; its line and column
// are found by scanning the (already validated) text.

struct PathElem {
  std::string key;  // used when !is_index
  std::size_t index = 0;
  bool is_index = false;
};
using Path = std::vector<PathElem>;

Path operator/(Path p, const std::string& key) {
  p.push_back({key, 0, false});
  return p;
}
Path operator/(Path p, std::size_t index) {
  p.push_back({{}, index, true});
  return p;
}

struct Scanner {
  std::string_view t;
  std::size_t i = 0;
  void ws() {
    while (i < t.size() && (t[i] == ' ' || t[i] == '\t' || t[i] == '\n' || t[i] == '\r')) ++i;
  }
  std::string_view string() {  // raw contents between the quotes
    const std::size_t start = ++i;
    while (i < t.size() && t[i] != '"') i += t[i] == '\\' ? 2 : 1;
    const std::string_view s = t.substr(start, std::min(i, t.size()) - start);
    ++i;
    return s;
  }
  void value() {
    ws();
    if (i >= t.size()) return;
    const char open = t[i];
    if (open == '"') {
      string();
    } else if (open == '{' || open == '[') {
      const char close = open == '{' ? '}' : ']';
      ++i;
      ws();
      if (i < t.size() && t[i] == close) {
        ++i;
        return;
      }
      while (i < t.size()) {
        if (open == '{') {
          ws();
          string();
          ws();
          ++i;  // ':'
        }
        value();
        ws();
        if (i >= t.size() || t[i++] == close) return;  // else ','
      }
    } else {
      while (i < t.size() && std::strchr(",]} \t\r\n", t[i]) == nullptr) ++i;
    }
  }
  // Offset of the value at `path`, or of the nearest enclosing value found.
  std::size_t locate(const Path& path) {
    i = 0;
    ws();
    for (const PathElem& e : path) {
      ws();
      if (i >= t.size()) break;
      const std::size_t here = i;
      if (!e.is_index) {
        if (t[i] != '{') return here;
        ++i;
        bool found = false;
        while (!found) {
          ws();
          if (i >= t.size() || t[i] != '"') return here;
          const std::string_view k = string();
          ws();
          ++i;  // ':'
          ws();
          if (k == e.key) {
            found = true;
          } else {
            value();
            ws();
            if (i >= t.size() || t[i] != ',') return here;
            ++i;
          }
        }
      } else {
        if (t[i] != '[') return here;
        ++i;
        for (std::size_t k = 0; k < e.index; ++k) {
          value();
          ws();
          if (i >= t.size() || t[i] != ',') return here;
          ++i;
        }
        ws();
      }
    }
    ws();
    return i;
  }
};

std::string path_text(const Path& p) {
  std::string s;
  for (const PathElem& e : p) s += e.is_index ? "[" + std::to_string(e.index) + "]" : "." + e.key;
  return s.empty() ? "document" : s.substr(s[0] == '.' ? 1 : 0);
}

class Reader {
 public:
  Reader(std::string_view text, const std::string& file) : text_(text), file_(file) {}

  [[noreturn]] void fail(const Path& at, const std::string& msg) const {
    Scanner s{text_};
    const auto [line, col] = maptext::line_col(text_, s.locate(at));
    throw InputError(file_, line, col, path_text(at) + ": " + msg);
  }

  const json& member(const json& obj, const Path& at, const char* key) const {
    const auto it = obj.find(key);
    if (it == obj.end()) fail(at, std::string("missing key '") + key + "'");
    return *it;
  }

  void only_keys(const json& obj, const Path& at, const std::set<std::string>& allowed) const {
    if (!obj.is_object()) fail(at, "expected an object");
    for (const auto& [k, v] : obj.items())
      if (!allowed.count(k)) fail(at / k, "unknown key '" + k + "'");
  }

  double number(const json& v, const Path& at) const {
    if (!v.is_number()) fail(at, "expected a number");
    return v.get<double>();
  }

  template <int D>
  Vec<D> point(const json& v, const Path& at) const {
    if (!v.is_array() || v.size() != D)
      fail(at, "expected a point [" + std::string(D == 2 ? "x, y" : "x, y, z") + "]");
    Vec<D> p;
    for (int i = 0; i < D; ++i) p[i] = number(v[i], at / static_cast<std::size_t>(i));
    return p;
  }

  const json& array(const json& v, const Path& at, const char* what) const {
    if (!v.is_array()) fail(at, std::string("expected an array of ") + what);
    return v;
  }

  std::vector<Vec2> ring(const json& v, const Path& at) const {
    array(v, at, "points [x, y]");
    std::vector<Vec2> r;
    r.reserve(v.size());
    for (std::size_t i = 0; i < v.size(); ++i) r.push_back(point<2>(v[i], at / i));
    return r;
  }

  template <int D>
  Aabb<D> bounds(const json& root) const {
    const Path at = Path{} / "bounds";
    const json& b = member(root, {}, "bounds");
    only_keys(b, at, {"min", "max"});
    return {point<D>(member(b, at, "min"), at / "min"), point<D>(member(b, at, "max"), at / "max")};
  }

  std::string source(const json& root) const {
    const auto it = root.find("source");
    if (it == root.end()) return {};
    if (!it->is_string()) fail(Path{} / "source", "expected a string");
    return it->get<std::string>();
  }

  World2 world2(const json& root) const {
    only_keys(root, {}, {"schema", "dim", "bounds", "obstacles", "source", "occupied_fraction"});
    const Aabb2 b = bounds<2>(root);
    const Path at = Path{} / "obstacles";
    const json& obs = array(member(root, {}, "obstacles"), at, "obstacles");
    std::vector<Polygon> polys(obs.size());
    for (std::size_t k = 0; k < obs.size(); ++k) {
      only_keys(obs[k], at / k, {"polygon", "holes"});
      polys[k].outer = ring(member(obs[k], at / k, "polygon"), at / k / "polygon");
      if (const auto h = obs[k].find("holes"); h != obs[k].end()) {
        array(*h, at / k / "holes", "rings");
        for (std::size_t j = 0; j < h->size(); ++j)
          polys[k].holes.push_back(ring((*h)[j], at / k / "holes" / j));
      }
    }
    std::optional<double> fraction;
    if (const auto f = root.find("occupied_fraction"); f != root.end()) {
      fraction = number(*f, Path{} / "occupied_fraction");
      if (!(*fraction >= 0 && *fraction <= 1))
        fail(Path{} / "occupied_fraction", "expected a fraction in [0, 1]");
    }
    try {
      return World2::create(b, std::move(polys), source(root), fraction);
    } catch (const WorldError& e) {
      if (e.issue == WorldIssue::BadBounds) fail(Path{} / "bounds", e.what());
      Path p = at / e.element;
      p = e.ring == 0 ? p / "polygon" : p / "holes" / (e.ring - 1);
      fail(p, e.what());
    }
  }

  World3 world3(const json& root) const {
    only_keys(root, {}, {"schema", "dim", "bounds", "triangles", "source"});
    const Aabb3 b = bounds<3>(root);
    const Path at = Path{} / "triangles";
    const json& tris = array(member(root, {}, "triangles"), at, "triangles");
    std::vector<Triangle3> soup(tris.size());
    for (std::size_t k = 0; k < tris.size(); ++k) {
      if (!tris[k].is_array() || tris[k].size() != 3)
        fail(at / k, "expected a triangle [[x,y,z],[x,y,z],[x,y,z]]");
      for (std::size_t v = 0; v < 3; ++v) soup[k][v] = point<3>(tris[k][v], at / k / v);
    }
    try {
      return World3::create(b, std::move(soup), source(root));
    } catch (const WorldError& e) {
      if (e.issue == WorldIssue::BadBounds) fail(Path{} / "bounds", e.what());
      fail(at / e.element, e.what());
    }
  }

 private:
  std::string_view text_;
  const std::string& file_;
};

}  // namespace

std::string world_to_json(const World2& w) {
  std::string out;
  put_header<2>(out, w.bounds());
  out += "  \"obstacles\": [";
  const auto& obs = w.obstacles();
  for (std::size_t k = 0; k < obs.size(); ++k) {
    out += k ? ",\n    " : "\n    ";
    out += "{\"polygon\": ";
    put_ring(out, obs[k].outer);
    if (!obs[k].holes.empty()) {
      out += ", \"holes\": [";
      for (std::size_t h = 0; h < obs[k].holes.size(); ++h) {
        if (h) out += ", ";
        put_ring(out, obs[k].holes[h]);
      }
      out += ']';
    }
    out += '}';
  }
  out += obs.empty() ? "],\n" : "\n  ],\n";
  out += "  \"source\": " + json_string(w.source());
  if (w.occupied_fraction()) {
    out += ",\n  \"occupied_fraction\": ";
    put_number(out, *w.occupied_fraction());
  }
  out += "\n}\n";
  return out;
}

std::string world_to_json(const World3& w) {
  std::string out;
  put_header<3>(out, w.bounds());
  out += "  \"triangles\": [";
  const auto& tris = w.triangles();
  for (std::size_t k = 0; k < tris.size(); ++k) {
    out += k ? ",\n    [" : "\n    [";
    for (int v = 0; v < 3; ++v) {
      if (v) out += ", ";
      put_point<3>(out, tris[k][v]);
    }
    out += ']';
  }
  out += tris.empty() ? "],\n" : "\n  ],\n";
  out += "  \"source\": " + json_string(w.source()) + "\n}\n";
  return out;
}

void write_world_json(const std::string& path, const World2& w) {
  write_text(path, world_to_json(w));
}
void write_world_json(const std::string& path, const World3& w) {
  write_text(path, world_to_json(w));
}

AnyWorld parse_world_json(std::string_view text, const std::string& file) {
  text = maptext::skip_bom(text);
  json root;
  try {
    root = json::parse(text.begin(), text.end());
  } catch (const json::parse_error& e) {
    const std::size_t at = e.byte > 0 ? e.byte - 1 : 0;
    const auto [line, col] = maptext::line_col(text, at);
    std::string msg = e.what();
    const std::size_t cut = msg.find(": ", msg.find("parse error"));
    if (cut != std::string::npos) msg = msg.substr(cut + 2);
    throw InputError(file, line, col, "invalid JSON: " + msg);
  } catch (const json::exception& e) {
    // e.g. out_of_range 406: a number literal too large for a double (found by fuzz_world_json).
    throw InputError(file, 0, 0, std::string("invalid JSON: ") + e.what());
  }
  const Reader r(text, file);
  if (!root.is_object()) r.fail({}, "expected a world.json object");
  const json& schema = r.member(root, {}, "schema");
  if (!schema.is_number_integer() || schema.get<std::int64_t>() != 1)
    r.fail(Path{} / "schema", "expected schema 1");
  const json& dim = r.member(root, {}, "dim");
  if (!dim.is_number_integer() || (dim.get<std::int64_t>() != 2 && dim.get<std::int64_t>() != 3))
    r.fail(Path{} / "dim", "expected dim 2 or 3");
  if (dim.get<std::int64_t>() == 2) return r.world2(root);
  return r.world3(root);
}

AnyWorld read_world_json(const std::string& path) {
  return parse_world_json(maptext::read_file(path), path);
}

}  // namespace ripsnav
