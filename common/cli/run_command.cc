#include "common/cli/commands.h"

namespace camrl::cli {

void AddRunCommand(CLI::App& app) {
  CLI::App* cmd = app.add_subcommand("run", "Start replay, learner and actors on this machine (not built yet)");
  cmd->callback([] { ExitOnError("run", UnavailableError("not built yet")); });
}

}  // namespace camrl::cli
