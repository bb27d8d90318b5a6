// What every Vantage program's main() shares: logging set up for a command
// line tool, and user errors turned into one line on stderr with the exit
// codes the README lists (2 bad input, 3 no reconstruction, 1 anything else).
#pragma once

#include <CLI/CLI.hpp>

namespace vantage::cli {

// Parses argv into `app` (its subcommands registered) and runs the chosen
// subcommand; returns the process exit code.
int RunCommandLine(CLI::App& app, int argc, char** argv);

}  // namespace vantage::cli
