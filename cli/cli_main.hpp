// The entry point shared by ripsnav and ripsnav-world: parses the command line with CLI11 and
// dispatches to the registered subcommand. Every user error ends as exactly one stderr line and
// exit code 2.
#pragma once
#include <span>

#include "cli/commands.hpp"

namespace ripsnav::cli {

int cli_main(int argc, char** argv, const char* description, std::span<const RegisterFn> commands);

}  // namespace ripsnav::cli
