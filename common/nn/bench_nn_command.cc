#include "common/cli/commands.h"

namespace camrl::cli {

void AddBenchNnCommand(CLI::App& app) {
  CLI::App* cmd = app.add_subcommand("nn", "NN updates and inferences per second (not built yet)");
  cmd->callback([] { ExitOnError("nn", UnavailableError("not built yet")); });
}

}  // namespace camrl::cli
