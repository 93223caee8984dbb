// ripsnav validate SCENARIO [--no-world]
// Parses the scenario, builds its world (built-in generator or map file) and checks the start,
// goal and event positions against it; prints the resolved scenario (every default filled in)
// as YAML. Any problem is one stderr line "FILE:LINE:COL: ..." and exit code 2.
#include <CLI/CLI.hpp>
#include <memory>
#include <string>

#include "cli/commands.hpp"
#include "maps/scenario.hpp"

namespace ripsnav::cli {

namespace {

struct ValidateOptions {
  std::string scenario;
  bool no_world = false;
};

int run_validate(const ValidateOptions& opt) {
  const Scenario s = load_scenario(opt.scenario);
  if (!opt.no_world) {
    const ScenarioWorld w = load_world(s);
    check_against_world(s, w);
  }
  write_stdout(resolved_yaml(s));
  return 0;
}

}  // namespace

Command register_validate(CLI::App& parent) {
  auto opt = std::make_shared<ValidateOptions>();
  CLI::App* app = parent.add_subcommand(
      "validate", "Check a scenario file and print it with every default filled in (YAML)");
  app->add_option("scenario", opt->scenario, "Scenario YAML")->required();
  app->add_flag("--no-world", opt->no_world,
                "Only parse the scenario: do not build the map or check positions against it");
  return {app, [opt] { return run_validate(*opt); }};
}

}  // namespace ripsnav::cli
