#include "maps/mesh.hpp"

#include <algorithm>
#include <bit>
#include <cctype>
#include <cmath>
#include <cstring>
#include <set>
#include <utility>

#include "maps/input_error.hpp"
#include "maps/map_text.hpp"

namespace ripsnav {
namespace {

using maptext::Line;
using maptext::quote;
using maptext::Token;

struct Ctx {
  const std::string& file;
  [[noreturn]] void fail(int line, int col, const std::string& msg) const {
    throw InputError(file, line, col, msg);
  }
};

// Line text without its '#' comment.
std::string_view strip_comment(std::string_view s) {
  const std::size_t h = s.find('#');
  return h == std::string_view::npos ? s : s.substr(0, h);
}

double coordinate(const Ctx& c, int line, const Token& t) {
  const auto v = maptext::parse_double(t.text);
  if (!v) c.fail(line, t.col, "expected a finite number, got " + quote(t.text));
  if (std::abs(*v) > kMaxAbsWorldCoordinate)
    c.fail(line, t.col, "coordinate " + quote(t.text) + " exceeds 1e12 in magnitude");
  return *v;
}

Vec3 vertex(const Ctx& c, int line, const std::vector<Token>& tok, std::size_t first) {
  if (tok.size() < first + 3) c.fail(line, 0, "expected a vertex 'x y z'");
  return Vec3(coordinate(c, line, tok[first]), coordinate(c, line, tok[first + 1]),
              coordinate(c, line, tok[first + 2]));
}

// Appends the fan triangulation of a polygon, dropping zero-area triangles.
void add_polygon(const Ctx& c, int line, MeshSoup& soup, const std::vector<Vec3>& verts,
                 const std::vector<std::size_t>& idx) {
  if (idx.size() < 3) c.fail(line, 0, "expected a face with at least 3 vertices");
  if (idx.size() > kMaxPolygonVertices)
    c.fail(line, 0, "face has more than " + std::to_string(kMaxPolygonVertices) + " vertices");
  if (soup.facets_read + (idx.size() - 2) > kMaxMeshFacets)
    c.fail(line, 0, "more than " + std::to_string(kMaxMeshFacets) + " facets");
  for (std::size_t i = 1; i + 1 < idx.size(); ++i) {
    const Triangle3 t{verts[idx[0]], verts[idx[i]], verts[idx[i + 1]]};
    ++soup.facets_read;
    if (is_degenerate(t)) {
      ++soup.degenerate_dropped;
    } else {
      soup.triangles.push_back(t);
    }
  }
}

std::size_t count_value(const Ctx& c, int line, const Token& t, std::size_t limit,
                        const char* what) {
  const auto v = maptext::parse_int(t.text);
  if (!v || *v < 0)
    c.fail(line, t.col, std::string("expected a ") + what + " count, got " + quote(t.text));
  if (static_cast<std::uint64_t>(*v) > limit) {
    c.fail(line, t.col,
           std::string(what) + " count " + std::to_string(*v) + " exceeds the limit of " +
               std::to_string(limit));
  }
  return static_cast<std::size_t>(*v);
}

bool is_off_keyword(std::string_view k) {
  if (k.size() < 3 || k.substr(k.size() - 3) != "OFF") return false;
  for (char ch : k.substr(0, k.size() - 3))
    if (ch != 'C' && ch != 'N' && ch != 'S' && ch != 'T') return false;
  return true;
}

std::string lower(std::string_view s) {
  std::string out(s);
  for (char& ch : out) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  return out;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// OFF

MeshSoup parse_off(std::string_view text, const std::string& file) {
  text = maptext::skip_bom(text);
  const Ctx c{file};
  MeshSoup soup;
  soup.format = MeshFormat::Off;
  // Content lines (comments stripped, blank lines skipped) with their tokens.
  std::vector<std::pair<int, std::vector<Token>>> lines;
  for (const Line& l : maptext::split_lines(text)) {
    auto tok = maptext::tokens(strip_comment(l.text));
    if (!tok.empty()) lines.emplace_back(l.number, std::move(tok));
  }
  if (lines.empty()) c.fail(1, 0, "empty file: expected the 'OFF' header");
  std::size_t li = 0;
  auto& head = lines[0].second;
  // Counts follow the keyword on the same line or on the next content line; some exporters
  // glue the first count to the keyword ("OFF8 6 12").
  std::vector<Token> counts(head.begin() + 1, head.end());
  if (!is_off_keyword(head[0].text)) {
    const std::string_view k = head[0].text;
    const std::size_t end = k.find("OFF") == std::string_view::npos ? 0 : k.find("OFF") + 3;
    if (end == 0 || end == k.size() || !is_off_keyword(k.substr(0, end)) ||
        !std::isdigit(static_cast<unsigned char>(k[end])))
      c.fail(lines[0].first, head[0].col,
             "expected the 'OFF' header (OFF, COFF, NOFF, STOFF, ..., optionally followed by "
             "the counts 'nv nf ne'), got " +
                 quote(k));
    counts.insert(counts.begin(), Token{k.substr(end), head[0].col + static_cast<int>(end)});
  }
  int counts_line = lines[0].first;
  li = 1;
  if (counts.empty()) {
    if (li >= lines.size()) c.fail(lines[0].first + 1, 0, "truncated OFF: expected 'nv nf ne'");
    counts = lines[li].second;
    counts_line = lines[li].first;
    ++li;
  }
  if (counts.size() < 2) c.fail(counts_line, 0, "expected the counts 'nv nf ne'");
  if (counts[0].text == "BINARY") c.fail(counts_line, counts[0].col, "binary OFF is not supported");
  const std::size_t nv = count_value(c, counts_line, counts[0], kMaxMeshVertices, "vertex");
  const std::size_t nf = count_value(c, counts_line, counts[1], kMaxMeshFacets, "face");
  // Every vertex and face needs a line: refuse counts the file cannot hold before allocating.
  if (nv + nf > lines.size() - li) {
    const int at = lines.back().first + 1;
    c.fail(at, 0,
           "truncated OFF: expected " + std::to_string(nv) + " vertices and " + std::to_string(nf) +
               " faces, found " + std::to_string(lines.size() - li) + " lines");
  }
  std::vector<Vec3> verts;
  verts.reserve(nv);
  for (std::size_t i = 0; i < nv; ++i, ++li)
    verts.push_back(vertex(c, lines[li].first, lines[li].second, 0));
  std::vector<std::size_t> idx;
  for (std::size_t f = 0; f < nf; ++f, ++li) {
    const int line = lines[li].first;
    const auto& tok = lines[li].second;
    const auto n = maptext::parse_int(tok[0].text);
    if (!n || *n < 3 || *n > static_cast<std::int64_t>(kMaxPolygonVertices)) {
      c.fail(line, tok[0].col,
             "expected a face vertex count in 3.." + std::to_string(kMaxPolygonVertices) +
                 ", got " + quote(tok[0].text));
    }
    if (tok.size() < static_cast<std::size_t>(*n) + 1)
      c.fail(line, 0, "expected " + std::to_string(*n) + " vertex indices");
    idx.clear();
    for (std::int64_t k = 1; k <= *n; ++k) {
      const auto v = maptext::parse_int(tok[k].text);
      if (!v || *v < 0 || static_cast<std::uint64_t>(*v) >= nv) {
        c.fail(line, tok[k].col,
               "expected a vertex index in 0.." + std::to_string(nv) + " (exclusive), got " +
                   quote(tok[k].text));
      }
      idx.push_back(static_cast<std::size_t>(*v));
    }
    add_polygon(c, line, soup, verts, idx);
  }
  return soup;
}

// ---------------------------------------------------------------------------------------------
// OBJ

MeshSoup parse_obj(std::string_view text, const std::string& file) {
  text = maptext::skip_bom(text);
  const Ctx c{file};
  MeshSoup soup;
  soup.format = MeshFormat::Obj;
  static const std::set<std::string_view> kIgnored = {"vt", "vn",     "vp",     "o", "g",
                                                      "s",  "usemtl", "mtllib", "l", "p"};
  std::set<std::string> warned;
  std::vector<Vec3> verts;
  std::vector<std::size_t> idx;
  bool any = false;
  for (const Line& l : maptext::split_lines(text)) {
    const auto tok = maptext::tokens(strip_comment(l.text));
    if (tok.empty()) continue;
    any = true;
    const std::string_view key = tok[0].text;
    if (key == "v") {
      if (verts.size() >= kMaxMeshVertices)
        c.fail(l.number, 0, "more than " + std::to_string(kMaxMeshVertices) + " vertices");
      verts.push_back(vertex(c, l.number, tok, 1));
    } else if (key == "f") {
      idx.clear();
      for (std::size_t k = 1; k < tok.size(); ++k) {
        const std::string_view ref = tok[k].text.substr(0, tok[k].text.find('/'));
        const auto v = maptext::parse_int(ref);
        if (!v)
          c.fail(l.number, tok[k].col, "expected a vertex reference, got " + quote(tok[k].text));
        const auto n = static_cast<std::int64_t>(verts.size());
        if (*v == 0) c.fail(l.number, tok[k].col, "vertex index 0 is invalid (OBJ counts from 1)");
        const std::int64_t i = *v > 0 ? *v - 1 : n + *v;
        if (i < 0 || i >= n) {
          c.fail(l.number, tok[k].col,
                 "vertex index " + std::to_string(*v) + " out of range: " + std::to_string(n) +
                     " vertices defined so far");
        }
        idx.push_back(static_cast<std::size_t>(i));
      }
      add_polygon(c, l.number, soup, verts, idx);
    } else if (!kIgnored.count(key) && warned.insert(std::string(key)).second) {
      soup.warnings.push_back(InputError::format(
          file, l.number, tok[0].col, "unsupported OBJ statement " + quote(key) + " ignored"));
    }
  }
  if (!any) c.fail(1, 0, "empty file: expected OBJ 'v' and 'f' statements");
  return soup;
}

// ---------------------------------------------------------------------------------------------
// STL

namespace {

std::uint32_t le32(const unsigned char* p) {
  return std::uint32_t{p[0]} | std::uint32_t{p[1]} << 8 | std::uint32_t{p[2]} << 16 |
         std::uint32_t{p[3]} << 24;
}

MeshSoup parse_stl_binary(std::string_view bytes, const std::string& file) {
  const Ctx c{file};
  MeshSoup soup;
  soup.format = MeshFormat::StlBinary;
  const auto* p = reinterpret_cast<const unsigned char*>(bytes.data());
  const std::uint32_t n = le32(p + 80);
  if (n > kMaxMeshFacets)
    c.fail(0, 0,
           "facet count " + std::to_string(n) + " exceeds the limit of " +
               std::to_string(kMaxMeshFacets));
  soup.triangles.reserve(n);
  for (std::uint32_t f = 0; f < n; ++f) {
    const unsigned char* rec = p + 84 + std::size_t{50} * f + 12;  // skip the normal
    Triangle3 t;
    for (int k = 0; k < 3; ++k)
      for (int a = 0; a < 3; ++a) {
        const float v = std::bit_cast<float>(le32(rec + 12 * k + 4 * a));
        if (!std::isfinite(v))
          c.fail(0, 0, "facet " + std::to_string(f) + " has a non-finite coordinate");
        t[k][a] = v;
      }
    ++soup.facets_read;
    if (is_degenerate(t)) {
      ++soup.degenerate_dropped;
    } else {
      soup.triangles.push_back(t);
    }
  }
  return soup;
}

MeshSoup parse_stl_ascii(std::string_view text, const std::string& file) {
  const Ctx c{file};
  MeshSoup soup;
  soup.format = MeshFormat::StlAscii;
  enum class St { Outside, Solid, Facet, Loop, EndLoop } st = St::Outside;
  std::vector<Vec3> loop;
  const std::vector<std::size_t> fan = {0, 1, 2};
  int last_line = 0;
  for (const Line& l : maptext::split_lines(text)) {
    last_line = l.number;
    const auto tok = maptext::tokens(l.text);
    if (tok.empty()) continue;
    const std::string key = lower(tok[0].text);
    auto expect = [&](const char* what) {
      c.fail(l.number, tok[0].col, std::string("expected ") + what + ", got " + quote(l.text));
    };
    switch (st) {
      case St::Outside:
        if (key != "solid") expect("'solid'");
        st = St::Solid;
        break;
      case St::Solid:
        if (key == "endsolid") {
          st = St::Outside;
        } else if (key == "facet") {
          if (soup.facets_read >= kMaxMeshFacets)
            c.fail(l.number, 0, "more than " + std::to_string(kMaxMeshFacets) + " facets");
          st = St::Facet;
        } else {
          expect("'facet normal' or 'endsolid'");
        }
        break;
      case St::Facet:
        if (key != "outer" || tok.size() != 2 || lower(tok[1].text) != "loop")
          expect("'outer loop'");
        loop.clear();
        st = St::Loop;
        break;
      case St::Loop:
        if (key == "vertex") {
          if (loop.size() == 3) c.fail(l.number, tok[0].col, "expected 'endloop' after 3 vertices");
          if (tok.size() != 4) c.fail(l.number, 0, "expected 'vertex x y z'");
          loop.push_back(vertex(c, l.number, tok, 1));
        } else if (key == "endloop") {
          if (loop.size() != 3)
            c.fail(l.number, tok[0].col,
                   "expected 3 vertices per facet, got " + std::to_string(loop.size()));
          add_polygon(c, l.number, soup, loop, fan);
          st = St::EndLoop;
        } else {
          expect("'vertex x y z' or 'endloop'");
        }
        break;
      case St::EndLoop:
        if (key != "endfacet") expect("'endfacet'");
        st = St::Solid;
        break;
    }
  }
  if (st == St::Solid) {
    soup.warnings.push_back(InputError::format(file, last_line + 1, 0, "missing 'endsolid'"));
  } else if (st != St::Outside) {
    c.fail(last_line + 1, 0, "truncated STL: file ends inside a facet");
  }
  return soup;
}

}  // namespace

MeshSoup parse_stl(std::string_view bytes, const std::string& file) {
  if (bytes.size() >= 84) {
    const std::uint64_t n = le32(reinterpret_cast<const unsigned char*>(bytes.data()) + 80);
    if (84 + 50 * n == bytes.size()) return parse_stl_binary(bytes, file);
  }
  const std::string_view text = maptext::skip_bom(bytes);
  std::size_t i = 0;
  while (i < text.size() && std::isspace(static_cast<unsigned char>(text[i]))) ++i;
  if (lower(text.substr(i, 5)) == "solid") return parse_stl_ascii(text, file);
  if (bytes.size() < 84) {
    throw InputError(file, "not an STL file: too short for binary STL (" +
                               std::to_string(bytes.size()) + " bytes) and no 'solid' header");
  }
  const std::uint64_t n = le32(reinterpret_cast<const unsigned char*>(bytes.data()) + 80);
  throw InputError(file, "not an STL file: binary STL with " + std::to_string(n) +
                             " facets needs " + std::to_string(84 + 50 * n) + " bytes, found " +
                             std::to_string(bytes.size()) + ", and there is no 'solid' header");
}

MeshSoup read_mesh(const std::string& path) {
  using maptext::iequals_suffix;
  if (iequals_suffix(path, ".off")) return parse_off(maptext::read_file(path), path);
  if (iequals_suffix(path, ".obj")) return parse_obj(maptext::read_file(path), path);
  if (iequals_suffix(path, ".stl")) return parse_stl(maptext::read_file(path), path);
  throw InputError(path, "unknown mesh format: expected a .off, .obj or .stl file");
}

MeshWorld mesh_to_world(MeshSoup soup, const std::string& file, const MeshOptions& options) {
  if (!(options.relative_margin >= 0) || !std::isfinite(options.relative_margin))
    throw InputError(file, "relative margin must be a finite number >= 0");
  if (soup.triangles.empty()) {
    throw InputError(file, soup.facets_read == 0
                               ? "mesh has no facets"
                               : "mesh has no facets of non-zero area (" +
                                     std::to_string(soup.degenerate_dropped) + " degenerate)");
  }
  Aabb3 bounds;
  if (options.bounds) {
    bounds = *options.bounds;
  } else {
    bounds.min = bounds.max = soup.triangles[0][0];
    for (const Triangle3& t : soup.triangles)
      for (const Vec3& v : t)
        bounds.min = bounds.min.cwiseMin(v), bounds.max = bounds.max.cwiseMax(v);
    const double m = options.relative_margin * (bounds.max - bounds.min).maxCoeff();
    bounds.min.array() -= m;
    bounds.max.array() += m;
  }
  MeshWorld out{[&] {
                  try {
                    return World3::create(bounds, std::move(soup.triangles), file);
                  } catch (const WorldError& e) {
                    throw InputError(file, std::string("cannot build the world: ") + e.what());
                  }
                }(),
                soup.format,
                soup.facets_read,
                soup.degenerate_dropped,
                0,
                std::move(soup.warnings)};
  if (soup.degenerate_dropped > 0) {
    out.warnings.push_back(InputError::format(file, 0, 0,
                                              "dropped " + std::to_string(soup.degenerate_dropped) +
                                                  " of " + std::to_string(soup.facets_read) +
                                                  " facets with zero area"));
  }
  std::size_t boundary = 0, nonmanifold = 0;
  for (const MeshComponent& comp : out.world.components()) {
    if (comp.closed) continue;
    ++out.open_components;
    boundary += comp.boundary_edges;
    nonmanifold += comp.nonmanifold_edges;
  }
  if (out.open_components > 0) {
    out.warnings.push_back(InputError::format(
        file, 0, 0,
        "open mesh: " + std::to_string(out.open_components) + " of " +
            std::to_string(out.world.components().size()) + " components are not closed (" +
            std::to_string(boundary) + " boundary edges, " + std::to_string(nonmanifold) +
            " non-manifold edges); they are treated as thin surfaces"));
  }
  return out;
}

MeshWorld load_mesh(const std::string& path, const MeshOptions& options) {
  return mesh_to_world(read_mesh(path), path, options);
}

}  // namespace ripsnav
