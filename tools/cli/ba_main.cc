// `vantage-ba`: `vantage ba` alone, linked without OpenCV and the ~150
// shared libraries it brings (GDAL, codecs), which take ~0.14 s to load and
// initialise on every start; `vantage ba` is what bench-ba times against
// Ceres' bundle_adjuster, process start included.
#include <CLI/CLI.hpp>

#include "tools/cli/cli_main.h"
#include "tools/cli/commands.h"

int main(int argc, char** argv) {
  CLI::App app{"Vantage: structure from motion and bundle adjustment"};
  vantage::cli::RegisterBaCommand(app);
  return vantage::cli::RunCommandLine(app, argc, argv);
}
