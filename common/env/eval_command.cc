#include "common/cli/commands.h"

namespace camrl::cli {

void AddEvalCommand(CLI::App& app) {
  CLI::App* cmd = app.add_subcommand("eval", "Evaluate an agent with the paper's protocol (not built yet)");
  cmd->callback([] { ExitOnError("eval", UnavailableError("not built yet")); });
}

}  // namespace camrl::cli
