// `camrl replay --config FILE [--domain N] [--experiment NAME]`: the replay-buffer service.
#include "common/cli/commands.h"
#include "common/cli/experiment_flags.h"
#include "common/config/config.h"
#include "replay/replay_service.h"

namespace camrl::cli {
namespace {

Status RunReplay(const ExperimentFlags& f) {
  // Overrides first, then validation; the replay reads no images, so data.dir may be empty.
  CAMRL_ASSIGN_OR_RETURN(ExperimentConfig config, LoadConfigWithOverrides(f));
  CAMRL_RETURN_IF_ERROR(config::Validate(config, /*require_data=*/false).WithContext(f.config));
  const std::atomic<bool>* stop = InstallStopSignalHandlers();
  CAMRL_ASSIGN_OR_RETURN(auto service, replay::ReplayService::Create(config));
  return service->Run(stop);
}

}  // namespace

void AddReplayCommand(CLI::App& app) {
  auto flags = std::make_shared<ExperimentFlags>();
  CLI::App* cmd = app.add_subcommand(
      "replay",
      "The replay-buffer service: takes trajectory chunks from actors, answers the learner's sample "
      "requests, publishes stats; stops on SIGINT/SIGTERM or a stop on the control topic");
  AddExperimentFlags(cmd, flags.get(), /*with_data=*/false);
  cmd->callback([flags] { ExitOnError("replay", RunReplay(*flags)); });
}

}  // namespace camrl::cli
