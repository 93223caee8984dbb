// ripsnav explain: prints what the planner saw at step K of a run folder (the library's
// explain_step, coordination/planner/explain.hpp).
#include <CLI/CLI.hpp>
#include <memory>
#include <string>

#include "cli/commands.hpp"
#include "coordination/planner/explain.hpp"

namespace ripsnav::cli {
namespace {

struct ExplainOptions {
  std::string dir;
  int step = 1;
  int limit = 40;
};

}  // namespace

Command register_explain(CLI::App& parent) {
  auto opt = std::make_shared<ExplainOptions>();
  CLI::App* app = parent.add_subcommand("explain", "Show what the planner saw at one step of a run");
  app->add_option("dir", opt->dir, "Run folder")->required();
  app->add_option("--step", opt->step, "Step to explain (1 = the first planned step)")->required();
  app->add_option("--limit", opt->limit, "Candidates to list (default 40)");
  return {app, [opt]() {
            write_stdout(explain_step(opt->dir, opt->step, opt->limit));
            return 0;
          }};
}

}  // namespace ripsnav::cli
