// `vantage-full`: every subcommand. Started by the `vantage` launcher
// (launcher_main.cc), which also serves `vantage ba` from the lighter
// `vantage-ba`; runnable on its own too.
#include <CLI/CLI.hpp>

#include "tools/cli/cli_main.h"
#include "tools/cli/commands.h"

int main(int argc, char** argv) {
  CLI::App app{"Vantage: structure from motion and bundle adjustment"};
  vantage::cli::RegisterAllCommands(app);
  return vantage::cli::RunCommandLine(app, argc, argv);
}
