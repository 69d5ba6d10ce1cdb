#include "common/cli/commands.h"

namespace camrl::cli {

void AddDatasetCommand(CLI::App& app) {
  CLI::App* cmd = app.add_subcommand("dataset", "Write a synthetic data set or draw a contact sheet (not built yet)");
  cmd->callback([] { ExitOnError("dataset", UnavailableError("not built yet")); });
}

}  // namespace camrl::cli
