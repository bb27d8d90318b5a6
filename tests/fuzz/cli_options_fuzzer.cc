// The command line: the input, cut at line breaks, is argv after "vantage".
// Every subcommand is registered as in vantage-full, and the whole line is
// parsed and validated (options, CLI11's checks, required options, extras);
// the top-level parse-complete callback, which CLI11 runs after all of that
// and before any subcommand's callback, then stops it, so nothing is
// computed or written. The value parsers the callbacks use (intrinsics,
// camera model, intrinsics refinement) are run on every argument instead.
#include <string>
#include <vector>

#include "ba/bundle_adjustment.h"
#include "tests/fuzz/fuzz_input.h"
#include "tools/cli/cli_main.h"
#include "tools/cli/commands.h"
#include "tools/cli/option_parsing.h"

namespace {

// Thrown once the command line is parsed, before anything runs.
struct Parsed {};

std::vector<std::string> SplitLines(std::string_view input) {
  std::vector<std::string> args;
  while (!input.empty()) {
    const size_t end = input.find('\n');
    args.emplace_back(input.substr(0, end));
    if (end == std::string_view::npos) break;
    input.remove_prefix(end + 1);
  }
  return args;
}

void ParseOnly(const std::vector<std::string>& args) {
  CLI::App app{"vantage"};
  vantage::cli::RegisterAllCommands(app);
  vantage::cli::ConfigureCommandLine(app);
  // The subcommands' callbacks own their option storage: they stay, and
  // this stops the run before them.
  app.parse_complete_callback([] { throw Parsed{}; });
  std::vector<char*> argv;
  std::string program = "vantage";
  argv.push_back(program.data());
  std::vector<std::string> copies = args;
  for (std::string& arg : copies) argv.push_back(arg.data());
  try {
    app.parse(static_cast<int>(argv.size()), argv.data());
  } catch (const CLI::ParseError&) {
    // A bad command line: CLI11 prints it and the CLI exits with 2.
  } catch (const Parsed&) {
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::vector<std::string> args =
      SplitLines(vantage::fuzz::AsText(data, size));
  vantage::fuzz::ExpectOnlyInputErrors([&] { ParseOnly(args); });
  for (const std::string& arg : args) {
    vantage::fuzz::ExpectOnlyInputErrors(
        [&] { vantage::cli::ParseIntrinsics(arg); });
    vantage::fuzz::ExpectOnlyInputErrors(
        [&] { vantage::cli::ParseImageCameraModel(arg); });
    vantage::fuzz::ExpectOnlyInputErrors(
        [&] { vantage::ParseIntrinsicsRefinement(arg); });
  }
  return 0;
}
