// Private to maps/scenario*.cpp: the checked YAML reader shared by the section parsers
// (scenario_sections.cpp), the top level (scenario_parse.cpp) and the writers.
#pragma once
#include <yaml-cpp/yaml.h>

#include <cstdint>
#include <filesystem>
#include <initializer_list>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "maps/generators.hpp"
#include "maps/map_text.hpp"
#include "maps/scenario.hpp"

namespace ripsnav::scenario_detail {

// Shortest round-trip text of v (std::to_chars).
std::string fmt(double v);
// How a node reads in messages: "a list", "the quoted string 'x'", ...
std::string node_kind(const YAML::Node& n);

// A mapping's entries, checked: scalar keys, each known and present once.
struct Fields {
  YAML::Node self;
  std::string path;  // dotted prefix for messages ("" at the top, "robots." below)
  std::vector<std::pair<std::string, std::pair<YAML::Node, YAML::Node>>> entries;  // key, (k, v)
  const std::pair<YAML::Node, YAML::Node>* find(std::string_view key) const {
    for (const auto& e : entries)
      if (e.first == key) return &e.second;
    return nullptr;
  }
  bool has(std::string_view key) const { return find(key) != nullptr; }
};

class Parser {
 public:
  Parser(std::string file, std::filesystem::path base, KeyMarks* marks)
      : file_(std::move(file)), base_(std::move(base)), marks_(marks) {}

  [[noreturn]] void fail(const YAML::Node& at, const std::string& msg) const;

  Fields fields(const YAML::Node& n, const std::string& path,
                std::initializer_list<std::string_view> allowed) const;

  const YAML::Node& require(const Fields& f, std::string_view key,
                            const std::string& why = "") const;

  double number(const YAML::Node& n, const std::string& name) const;

  // Number with a range check; `range` describes it for the message.
  template <class Ok>
  double number(const YAML::Node& n, const std::string& name, Ok ok,
                const std::string& range) const {
    const double v = number(n, name);
    if (!ok(v))
      fail(n, name + ": expected a number " + range + ", got " + maptext::quote(n.Scalar()));
    return v;
  }
  double positive(const YAML::Node& n, const std::string& name) const;

  std::int64_t integer(const YAML::Node& n, const std::string& name, std::int64_t lo,
                       std::int64_t hi) const;

  std::uint64_t seed(const YAML::Node& n, const std::string& name) const;

  std::string text(const YAML::Node& n, const std::string& name) const;

  template <class E>
  E choice(const YAML::Node& n, const std::string& name,
           std::initializer_list<std::pair<std::string_view, E>> options) const {
    if (n.IsScalar())
      for (const auto& [word, value] : options)
        if (n.Scalar() == word) return value;
    std::string msg = name + ": expected one of";
    for (const auto& o : options) (msg += ' ') += o.first;
    fail(n, msg + ", got " + node_kind(n));
  }

  std::vector<double> point(const YAML::Node& n, const std::string& name, int dim) const;

  std::string path(const YAML::Node& n, const std::string& name) const;

  void mark(const std::string& key, const YAML::Node& n) const;

  const std::string& file() const { return file_; }

 private:
  std::string file_;
  std::filesystem::path base_;
  KeyMarks* marks_ = nullptr;
};

// The sections of a scenario (scenario_sections.cpp), in the order parse() reads them.
void parse_map(const Parser& p, const YAML::Node& n, int dim, const YAML::Node& dim_node,
               MapSpec& m);
void parse_robots(const Parser& p, const YAML::Node& n, Scenario& s,
                  const std::optional<BuiltinFrame>& frame);
void parse_delta(const Parser& p, const Fields& top, Scenario& s);
void parse_goal(const Parser& p, const Fields& top, Scenario& s,
                const std::optional<BuiltinFrame>& frame);
void parse_planner(const Parser& p, const YAML::Node& n, PlannerSpec& pl);
void parse_events(const Parser& p, const YAML::Node& n, Scenario& s);

}  // namespace ripsnav::scenario_detail
