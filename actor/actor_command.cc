#include "common/cli/commands.h"

namespace camrl::cli {

void AddActorCommand(CLI::App& app) {
  CLI::App* cmd = app.add_subcommand("actor", "An actor process stepping environments (not built yet)");
  cmd->callback([] { ExitOnError("actor", UnavailableError("not built yet")); });
}

}  // namespace camrl::cli
