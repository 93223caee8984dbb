// The `ripsnav bench` experiments that live in files of their own. Each adds its subcommand to
// the bench app and returns what runs it once the command line parsed (see cli/commands.hpp for
// the contract).
#pragma once
#include <functional>

namespace CLI {
class App;
}

namespace ripsnav::cli::bench {

// bench fig6.1: the thesis-dense mission's eight snapshots as one montage (cli/bench_fig61.cpp).
std::function<int()> add_fig61(CLI::App& bench);
// bench stress: seeded random certified missions (cli/bench_stress.cpp).
std::function<int()> add_stress(CLI::App& bench);
// bench doors: issue 18's sweep over the grid maps rooms and maze (cli/bench_doors.cpp).
std::function<int()> add_doors(CLI::App& bench);

}  // namespace ripsnav::cli::bench
