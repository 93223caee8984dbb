// ripsnav command-line entry point: parses the command line with CLI11 and dispatches to the
// registered subcommand. Every user error ends as exactly one stderr line and exit code 2.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>
#include <stdexcept>
#include <string>
#include <vector>

#include "cli/commands.hpp"
#include "maps/input_error.hpp"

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

constexpr int kExitInputError = 2;
constexpr int kExitInternalError = 1;

// Prints `msg` as exactly one line on stderr (embedded line breaks become "; ").
void print_error_line(const std::string& msg) {
  std::string line;
  for (const char c : msg) {
    if (c == '\n' || c == '\r') {
      if (!line.empty() && line.back() != ' ') line += "; ";
    } else {
      line += c;
    }
  }
  while (!line.empty() && (line.back() == ' ' || line.back() == ';')) line.pop_back();
  std::fprintf(stderr, "%s\n", line.c_str());
}

}  // namespace

namespace ripsnav::cli {

void write_stdout(std::string_view text) {
  if (std::fwrite(text.data(), 1, text.size(), stdout) != text.size() || std::fflush(stdout) != 0) {
    throw std::runtime_error("cannot write to stdout");
  }
}

}  // namespace ripsnav::cli

int main(int argc, char** argv) {
  CLI::App app{"ripsnav: robot-team navigation on Vietoris-Rips complexes", "ripsnav"};
  app.set_version_flag("--version", RIPSNAV_VERSION);
  app.require_subcommand(0, 1);  // none is reported below, with the list of subcommands
  std::vector<ripsnav::cli::Command> commands;
  for (const auto reg : kCommands) commands.push_back(reg(app));

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);  // --help / --version: stdout, exit 0
    print_error_line(std::string("ripsnav: ") + e.what());
    return kExitInputError;
  }

  try {
    for (const auto& c : commands) {
      if (c.app->parsed()) return c.run();
    }
  } catch (const ripsnav::InputError& e) {
    print_error_line(e.what());
    return kExitInputError;
  } catch (const std::exception& e) {
    print_error_line(std::string("ripsnav: internal error: ") + e.what());
    return kExitInternalError;
  }
  std::string names;
  for (const auto& c : commands) names += (names.empty() ? "" : ", ") + c.app->get_name();
  print_error_line("ripsnav: expected a subcommand (" + names + "); see ripsnav --help");
  return kExitInputError;
}
