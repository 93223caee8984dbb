#include "cli/cli_main.hpp"

#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>
#include <stdexcept>
#include <string>
#include <vector>

#include "maps/input_error.hpp"
#include "cli/version.hpp"

namespace ripsnav::cli {
namespace {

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

void write_stdout(std::string_view text) {
  if (std::fwrite(text.data(), 1, text.size(), stdout) != text.size() || std::fflush(stdout) != 0) {
    throw std::runtime_error("cannot write to stdout");
  }
}

int cli_main(int argc, char** argv, const char* description, std::span<const RegisterFn> commands_in) {
  CLI::App app{description, "ripsnav"};
  app.set_version_flag("--version", cli::version());
  app.require_subcommand(0, 1);  // none is reported below, with the list of subcommands
  std::vector<Command> commands;
  for (const auto reg : commands_in) commands.push_back(reg(app));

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
  } catch (const InputError& e) {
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

}  // namespace ripsnav::cli
