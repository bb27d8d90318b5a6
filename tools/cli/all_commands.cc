#include "tools/cli/commands.h"

namespace vantage::cli {

void RegisterAllCommands(CLI::App& app) {
  RegisterBaCommand(app);
  RegisterBenchBaCommand(app);
  RegisterSynthBaCommand(app);
  RegisterBenchMapperCommand(app);
  RegisterBenchRetrievalCommand(app);
  RegisterFeaturesCommand(app);
  RegisterMatchCommand(app);
  RegisterMergeCommand(app);
  RegisterStatusCommand(app);
  RegisterReconstructCommand(app);
  RegisterEvaluateCommand(app);
  RegisterInspectCommand(app);
  RegisterUndistortCommand(app);
  RegisterExportCommand(app);
  RegisterExportColmapDbCommand(app);
  RegisterImportColmapDbCommand(app);
}

}  // namespace vantage::cli
