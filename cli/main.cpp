// ripsnav command-line entry point (cli/cli_main.hpp): the table of subcommands.
#include "cli/cli_main.hpp"

namespace {

// Add new subcommands here, one per line (and declare their register function in
// cli/commands.hpp).
// clang-format off
constexpr ripsnav::cli::RegisterFn kCommands[] = {
    ripsnav::cli::register_complex,
    ripsnav::cli::register_run,
    ripsnav::cli::register_explain,
    ripsnav::cli::register_validate,
    ripsnav::cli::register_check,
    ripsnav::cli::register_render,
    ripsnav::cli::register_bench,
    ripsnav::cli::register_agent,
};
// clang-format on

}  // namespace

int main(int argc, char** argv) {
  return ripsnav::cli::cli_main(argc, argv, "ripsnav: robot-team navigation on Vietoris-Rips complexes",
                                kCommands);
}
