// The `vantage` executable: parses the subcommand and turns user errors into
// one line on stderr and exit code 2.
#include <glog/logging.h>

#include <CLI/CLI.hpp>
#include <iostream>

#include "pipeline/model/error.h"
#include "tools/cli/commands.h"
#include "tools/cli/huge_pages.h"

int main(int argc, char** argv) {
  vantage::cli::ReexecWithHugePagesIfNeeded(argv);
  google::InitGoogleLogging(argv[0]);
  FLAGS_logtostderr = true;
  // Ceres reports each rejected LM step (a failed Cholesky under too little
  // damping) as a warning; LM recovers by itself, so only errors are shown.
  FLAGS_minloglevel = google::GLOG_ERROR;

  CLI::App app{"Vantage: structure from motion and bundle adjustment"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "vantage 0.1.0");
  vantage::cli::RegisterBaCommand(app);
  vantage::cli::RegisterBenchBaCommand(app);
  vantage::cli::RegisterSynthBaCommand(app);
  vantage::cli::RegisterFeaturesCommand(app);
  vantage::cli::RegisterMatchCommand(app);
  vantage::cli::RegisterReconstructCommand(app);
  vantage::cli::RegisterEvaluateCommand(app);
  vantage::cli::RegisterInspectCommand(app);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : 2;
  } catch (const vantage::InputError& e) {
    std::cerr << "vantage: error: " << e.what() << "\n";
    return 2;
  } catch (const vantage::ReconstructionFailure& e) {
    std::cerr << "vantage: " << e.what() << "\n";
    return 3;
  } catch (const std::exception& e) {
    std::cerr << "vantage: error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
