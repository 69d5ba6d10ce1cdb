#include "common/cli/commands.h"

namespace camrl::cli {

void AddLearnerCommand(CLI::App& app) {
  CLI::App* cmd = app.add_subcommand("learner", "The learner service (not built yet)");
  cmd->callback([] { ExitOnError("learner", UnavailableError("not built yet")); });
}

}  // namespace camrl::cli
