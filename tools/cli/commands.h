// One function per subcommand: it declares the subcommand's options on the
// app and sets the callback that runs it. No algorithm code lives in tools/.
#pragma once

#include <CLI/CLI.hpp>

namespace vantage::cli {

void RegisterBaCommand(CLI::App& app);
void RegisterBenchBaCommand(CLI::App& app);
void RegisterSynthBaCommand(CLI::App& app);
void RegisterBenchMapperCommand(CLI::App& app);
void RegisterBenchRetrievalCommand(CLI::App& app);
void RegisterFeaturesCommand(CLI::App& app);
void RegisterMatchCommand(CLI::App& app);
void RegisterMergeCommand(CLI::App& app);
void RegisterStatusCommand(CLI::App& app);
void RegisterEvaluateCommand(CLI::App& app);
void RegisterReconstructCommand(CLI::App& app);
void RegisterInspectCommand(CLI::App& app);
void RegisterUndistortCommand(CLI::App& app);
void RegisterExportCommand(CLI::App& app);
void RegisterExportColmapDbCommand(CLI::App& app);
void RegisterImportColmapDbCommand(CLI::App& app);

// Every subcommand above, as vantage-full offers them.
void RegisterAllCommands(CLI::App& app);

}  // namespace vantage::cli
