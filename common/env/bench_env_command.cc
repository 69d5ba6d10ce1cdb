#include "common/cli/commands.h"

namespace camrl::cli {

void AddBenchEnvCommand(CLI::App& app) {
  CLI::App* cmd = app.add_subcommand("env", "Simulator steps per second (not built yet)");
  cmd->callback([] { ExitOnError("env", UnavailableError("not built yet")); });
}

}  // namespace camrl::cli
