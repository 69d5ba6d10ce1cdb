#include "common/cli/commands.h"

namespace camrl::cli {

void AddBenchTransportCommand(CLI::App& app) {
  CLI::App* cmd = app.add_subcommand("transport", "DDS throughput and latency (not built yet)");
  cmd->callback([] { ExitOnError("transport", UnavailableError("not built yet")); });
}

}  // namespace camrl::cli
