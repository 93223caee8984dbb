// ripsnav check DIR [--per-component]: prints the first violation or "clean: N steps, M robots"
// (N = steps after the initial configuration, M robots at the end). Exit 0 clean, 1 violation,
// 2 bad input. The verification is the library's (coordination/mission/check_run.hpp).
#include <CLI/CLI.hpp>
#include <memory>
#include <string>

#include "cli/commands.hpp"
#include "coordination/mission/check_run.hpp"

namespace ripsnav::cli {
namespace {

struct CheckOptions {
  std::string dir;
  bool per_component = false;
};

}  // namespace

Command register_check(CLI::App& parent) {
  auto opts = std::make_shared<CheckOptions>();
  CLI::App* app = parent.add_subcommand(
      "check", "Re-verify a run folder step by step with the safety certificate");
  app->add_option("dir", opts->dir,
                  "run folder (world.json, trajectory.csv, paths.csv, summary.json)")
      ->required();
  app->add_flag("--per-component", opts->per_component,
                "after failures, require connectivity only within each sensing component of the "
                "active robots at the step the failure appears");
  return {app, [opts] {
            const RunCheck res = check_run_folder(opts->dir, opts->per_component);
            write_stdout(res.line);
            return res.clean ? 0 : 1;  // 1: a violation
          }};
}

}  // namespace ripsnav::cli
