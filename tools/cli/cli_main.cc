#include "tools/cli/cli_main.h"

#include <glog/logging.h>

#include <filesystem>
#include <iostream>

#include "pipeline/base/error.h"

namespace vantage::cli {

void ConfigureCommandLine(CLI::App& app) {
  app.require_subcommand(1);
  app.set_version_flag("--version", "vantage 0.1.0");
}

namespace {
std::vector<std::string>& StoredArguments() {
  static std::vector<std::string> arguments;
  return arguments;
}
}  // namespace

const std::vector<std::string>& CommandLineArguments() {
  return StoredArguments();
}

int RunCommandLine(CLI::App& app, int argc, char** argv) {
  StoredArguments().assign(argv + 1, argv + argc);
  google::InitGoogleLogging(argv[0]);
  FLAGS_logtostderr = true;
  // Ceres reports each rejected LM step (a failed Cholesky under too little
  // damping) as a warning; LM recovers by itself, so only errors are shown.
  FLAGS_minloglevel = google::GLOG_ERROR;

  ConfigureCommandLine(app);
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
  } catch (const vantage::IoError& e) {
    std::cerr << "vantage: error: " << e.what() << "\n";
    return 4;
  } catch (const std::filesystem::filesystem_error& e) {
    // A std::filesystem call without an error_code: the system refused.
    std::cerr << "vantage: error: " << e.what() << "\n";
    return 4;
  } catch (const std::exception& e) {
    std::cerr << "vantage: error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}

}  // namespace vantage::cli
