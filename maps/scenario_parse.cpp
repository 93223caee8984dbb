#include "maps/scenario_parse.hpp"

#include <yaml-cpp/eventhandler.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <sstream>

#include "maps/input_error.hpp"
#include "maps/map_text.hpp"
#include "maps/points_csv.hpp"

namespace ripsnav {
namespace scenario_detail {

namespace fs = std::filesystem;

std::string fmt(double v) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

std::string node_kind(const YAML::Node& n) {
  switch (n.Type()) {
    case YAML::NodeType::Null:
      return "nothing";
    case YAML::NodeType::Sequence:
      return "a list";
    case YAML::NodeType::Map:
      return "a mapping";
    case YAML::NodeType::Scalar:
      return (n.Tag() == "!" ? "the quoted string " : "") + maptext::quote(n.Scalar());
    default:
      return "nothing";
  }
}

void Parser::fail(const YAML::Node& at, const std::string& msg) const {
  const YAML::Mark m = at.Mark();
  if (m.line < 0) throw InputError(file_, msg);
  throw InputError(file_, m.line + 1, m.column + 1, msg);
}

Fields Parser::fields(const YAML::Node& n, const std::string& path,
                      std::initializer_list<std::string_view> allowed) const {
  const std::string name = path.empty() ? "scenario" : path;
  if (!n.IsMap()) fail(n, name + ": expected a mapping, got " + node_kind(n));
  Fields f{n, path.empty() ? "" : path + ".", {}};
  for (auto it = n.begin(); it != n.end(); ++it) {
    const YAML::Node key = it->first;
    if (!key.IsScalar()) fail(key, name + ": expected a key name, got " + node_kind(key));
    const std::string k = key.Scalar();
    if (std::find(allowed.begin(), allowed.end(), k) == allowed.end()) {
      std::string msg = "unknown key " + maptext::quote(f.path + k) + "; expected one of:";
      for (const auto a : allowed) (msg += ' ') += a;
      fail(key, msg);
    }
    if (f.has(k)) fail(key, "duplicate key " + maptext::quote(f.path + k));
    if (it->second.IsNull() && !(path.empty() && k == "events"))
      fail(key, f.path + k + ": expected a value, got nothing");
    f.entries.push_back({k, {key, it->second}});
    mark(f.path + k, it->second.IsNull() ? key : it->second);  // empty events: at the key
  }
  return f;
}

const YAML::Node& Parser::require(const Fields& f, std::string_view key,
                                  const std::string& why) const {
  const auto* e = f.find(key);
  if (e == nullptr) {
    const std::string where = f.path.empty() ? "scenario" : f.path.substr(0, f.path.size() - 1);
    fail(f.self, where + ": missing required key " + maptext::quote(key) + why);
  }
  return e->second;
}

double Parser::number(const YAML::Node& n, const std::string& name) const {
  if (n.IsScalar() && n.Tag() != "!") {
    const ParsedNumber p = parse_number(n.Scalar());
    if (p.ok()) return p.value;
  }
  fail(n, name + ": expected a finite number, got " + node_kind(n));
}

double Parser::positive(const YAML::Node& n, const std::string& name) const {
  return number(
      n, name, [](double v) { return v > 0.0; }, "> 0");
}

std::int64_t Parser::integer(const YAML::Node& n, const std::string& name, std::int64_t lo,
                             std::int64_t hi) const {
  std::optional<std::int64_t> v;
  if (n.IsScalar() && n.Tag() != "!") v = maptext::parse_int(n.Scalar());
  if (!v || *v < lo || *v > hi)
    fail(n, name + ": expected an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) +
                "], got " + node_kind(n));
  return *v;
}

std::uint64_t Parser::seed(const YAML::Node& n, const std::string& name) const {
  if (n.IsScalar() && n.Tag() != "!") {
    std::string_view s = n.Scalar();
    std::uint64_t v = 0;
    const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
    if (!s.empty() && ec == std::errc{} && end == s.data() + s.size()) return v;
  }
  fail(n, name + ": expected an integer in [0, 18446744073709551615], got " + node_kind(n));
}

std::string Parser::text(const YAML::Node& n, const std::string& name) const {
  if (!n.IsScalar() || n.Scalar().empty())
    fail(n, name + ": expected a non-empty string, got " + node_kind(n));
  return n.Scalar();
}

std::vector<double> Parser::point(const YAML::Node& n, const std::string& name, int dim) const {
  if (!n.IsSequence() || static_cast<int>(n.size()) != dim)
    fail(n, name + ": expected a list of " + std::to_string(dim) + " numbers, got " + node_kind(n) +
                (n.IsSequence() ? " of " + std::to_string(n.size()) : ""));
  std::vector<double> p;
  for (std::size_t i = 0; i < n.size(); ++i) {
    p.push_back(number(n[i], name + "[" + std::to_string(i) + "]"));
    if (std::abs(p.back()) > kMaxAbsWorldCoordinate)
      fail(n[i], name + ": coordinate beyond the limit of 1e12");
  }
  return p;
}

std::string Parser::path(const YAML::Node& n, const std::string& name) const {
  const std::string p = text(n, name);
  return (base_ / fs::path(p)).lexically_normal().string();
}

void Parser::mark(const std::string& key, const YAML::Node& n) const {
  const YAML::Mark k = n.Mark();
  if (marks_ != nullptr && k.line >= 0) marks_->at.push_back({key, {k.line + 1, k.column + 1}});
}

}  // namespace scenario_detail

namespace {

using namespace scenario_detail;

// Records where each document starts; ignores everything else.
class DocumentStarts : public YAML::EventHandler {
 public:
  YAML::Mark start;
  void OnDocumentStart(const YAML::Mark& m) override { start = m; }
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark&, YAML::anchor_t) override {}
  void OnAlias(const YAML::Mark&, YAML::anchor_t) override {}
  void OnScalar(const YAML::Mark&, const std::string&, YAML::anchor_t,
                const std::string&) override {}
  void OnSequenceStart(const YAML::Mark&, const std::string&, YAML::anchor_t,
                       YAML::EmitterStyle::value) override {}
  void OnSequenceEnd() override {}
  void OnMapStart(const YAML::Mark&, const std::string&, YAML::anchor_t,
                  YAML::EmitterStyle::value) override {}
  void OnMapEnd() override {}
};

// Exactly one document. yaml-cpp 0.7 does not consume a ',' outside any collection (",a" or
// "{a: 1},"): every further document starts at that same token, so YAML::LoadAll never ends.
// The document loop here is bounded and reports such a token.
void check_single_document(std::string_view text, const std::string& name) {
  std::istringstream in{std::string(text)};
  YAML::Parser parser(in);
  std::vector<YAML::Mark> starts;
  for (int k = 0; k < 3; ++k) {
    DocumentStarts d;
    if (!parser.HandleNextDocument(d)) break;
    if (!starts.empty() && d.start.pos == starts.back().pos)
      throw InputError(name, d.start.line + 1, d.start.column + 1,
                       "invalid YAML: unexpected ',' outside a flow collection");
    starts.push_back(d.start);
  }
  if (starts.size() > 1)
    throw InputError(name, starts[1].line + 1, starts[1].column + 1,
                     "expected one YAML document, got more");
}

// The one document of `text`, checked to be a non-empty YAML document.
YAML::Node load_root(std::string_view text, const std::string& name) {
  if (text.size() > kMaxScenarioBytes)
    throw InputError(name, "scenario is larger than the limit of " +
                               std::to_string(kMaxScenarioBytes) + " bytes");
  text = maptext::skip_bom(text);
  YAML::Node root;
  try {
    check_single_document(text, name);
    root = YAML::Load(std::string(text));
  } catch (const YAML::Exception& e) {
    if (e.mark.line < 0) throw InputError(name, "invalid YAML: " + e.msg);
    throw InputError(name, e.mark.line + 1, e.mark.column + 1, "invalid YAML: " + e.msg);
  }
  if (root.IsNull())
    throw InputError(name, 1, 1,
                     "expected a mapping of scenario keys (dim, map, robots, ...), got an empty "
                     "file");
  return root;
}

Scenario parse(std::string_view text, const std::string& name) {
  fs::path base = fs::path(name).parent_path();
  std::error_code ec;
  base = fs::absolute(base.empty() ? fs::path(".") : base, ec);
  Scenario s;
  s.file = name;
  Parser p(name, base, &s.marks);
  const YAML::Node root = load_root(text, name);
  const Fields top = p.fields(root, "",
                              {"dim", "map", "radius", "delta", "robots", "goal", "heuristic",
                               "mode", "max_steps", "planner", "events"});
  const YAML::Node& dim_node = p.require(top, "dim");
  s.dim = static_cast<int>(p.integer(dim_node, "dim", 2, 3));
  parse_map(p, p.require(top, "map"), s.dim, dim_node, s.map);
  std::optional<BuiltinFrame> frame;
  if (s.map.source == MapSource::Builtin)
    frame = builtin_frame(generator_def(s.map));
  if (const auto* e = top.find("radius")) {
    s.radius = p.number(
        e->second, "radius", [](double v) { return v > 0.0 && v <= 1e9; }, "in (0, 1e9]");
  } else if (frame) {
    s.radius = frame->R;
  } else {
    p.require(top, "radius", " (file maps have no default radius)");
  }
  parse_robots(p, p.require(top, "robots"), s, frame);
  parse_delta(p, top, s);
  parse_goal(p, top, s, frame);
  if (const auto* e = top.find("heuristic"))
    s.heuristic = p.choice<Heuristic>(
        e->second, "heuristic",
        {{"geodesic", Heuristic::Geodesic}, {"euclidean", Heuristic::Euclidean}});
  if (const auto* e = top.find("mode"))
    s.mode = p.choice<PlannerMode>(
        e->second, "mode",
        {{"centralized", PlannerMode::Centralized}, {"decentralized", PlannerMode::Decentralized}});
  if (const auto* e = top.find("max_steps"))
    s.max_steps = p.integer(e->second, "max_steps", 1, kMaxScenarioSteps);
  if (const auto* e = top.find("planner")) parse_planner(p, e->second, s.planner);
  if (const auto* e = top.find("events")) parse_events(p, e->second, s);
  if (s.goal.region == GoalRegion::Geodesic && s.heuristic != Heuristic::Geodesic)
    check_mode(s);  // its goal.region rule, at the key
  return s;
}

}  // namespace

Scenario parse_scenario(std::string_view text, const std::string& name) {
  return parse(text, name);
}

Scenario load_scenario(const std::string& path) {
  return parse_scenario(maptext::read_file(path, kMaxScenarioBytes), path);
}

}  // namespace ripsnav
