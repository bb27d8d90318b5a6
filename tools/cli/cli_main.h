// What every Vantage program's main() shares: logging set up for a command
// line tool, and user errors turned into one line on stderr with the exit
// codes the README lists (2 bad input, 3 no reconstruction, 4 an I/O
// failure, 1 anything else: a bug).
#pragma once

#include <CLI/CLI.hpp>
#include <string>
#include <vector>

namespace vantage::cli {

// What every Vantage program requires of its command line: exactly one
// subcommand, and --version. Separate from RunCommandLine so that the
// option-parsing fuzz harness parses exactly what the programs parse.
void ConfigureCommandLine(CLI::App& app);

// Parses argv into `app` (its subcommands registered) and runs the chosen
// subcommand; returns the process exit code.
int RunCommandLine(CLI::App& app, int argc, char** argv);

// argv[1..] of this process as RunCommandLine received it: what
// `reconstruct --slurm` hands on to its jobs.
const std::vector<std::string>& CommandLineArguments();

}  // namespace vantage::cli
