// Subcommand registry. Each subcommand lives in cli/<name>_cmd.cpp and exposes one register
// function, declared here and listed in the table in main.cpp. Registering adds the subcommand
// and its options to the parent app; the returned Command runs only after the whole command line
// parsed.
//
// Contract for run():
//  * returns the exit code (0 = success); writes to stdout only once its result is complete, so a
//    failing command prints nothing on stdout;
//  * reports bad user input by throwing ripsnav::InputError (main prints e.what() as one stderr
//    line and exits with 2).
//  * Option errors use the option name as the FILE part: "--delta: expected a number in (0, R/2)
//    = (0, 5.0), got '7'". Input-file errors use the path: "pts.csv:3:5: expected a number ...".
#pragma once
#include <functional>
#include <string_view>

namespace CLI {
class App;
}

namespace ripsnav::cli {

struct Command {
  CLI::App* app = nullptr;   // the subcommand, owned by the parent app
  std::function<int()> run;  // options are bound by the register function
};

using RegisterFn = Command (*)(CLI::App& parent);

// ripsnav complex: Rips complex, fences, virtual nodes and frontier of a point set as JSON.
Command register_complex(CLI::App& parent);

// ripsnav run: runs a mission and writes its run folder.
Command register_run(CLI::App& parent);

// ripsnav explain: what the planner saw at one step of a run.
Command register_explain(CLI::App& parent);

// ripsnav validate: prints the fully resolved scenario or its first error.
Command register_validate(CLI::App& parent);
// ripsnav check DIR: re-verify a run folder with the safety certificate (exit 0/1/2).
Command register_check(CLI::App& parent);
// ripsnav render: PNG frames (and optionally a video) of a run folder.
Command register_render(CLI::App& parent);
// ripsnav bench: the thesis's experiments (fig6.1 snapshots, fig6.2 grids), large-team timings
// (scale) and seeded random certified missions (stress).
Command register_bench(CLI::App& parent);

// ripsnav agent: robots' agents of a DDS team as one process (cli/dds_mode.hpp).
Command register_agent(CLI::App& parent);

// Writes a finished result to stdout (and flushes). Commands use it for their single output.
void write_stdout(std::string_view text);

}  // namespace ripsnav::cli
