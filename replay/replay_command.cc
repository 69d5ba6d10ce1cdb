#include "common/cli/commands.h"

namespace camrl::cli {

void AddReplayCommand(CLI::App& app) {
  CLI::App* cmd = app.add_subcommand("replay", "The replay-buffer service (not built yet)");
  cmd->callback([] { ExitOnError("replay", UnavailableError("not built yet")); });
}

}  // namespace camrl::cli
