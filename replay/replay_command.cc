// `camrl replay --config FILE [--domain N] [--experiment NAME] [--accounting FILE]`: the
// replay-buffer service.
#include "common/cli/commands.h"
#include "common/cli/experiment_flags.h"
#include "common/config/config.h"
#include "replay/replay_service.h"

namespace camrl::cli {
namespace {

struct ReplayFlags {
  ExperimentFlags experiment;
  std::string accounting;
  std::string snapshot;
};

Status RunReplay(const ReplayFlags& f) {
  // Overrides first, then validation; the replay reads no images, so data.dir may be empty.
  CAMRL_ASSIGN_OR_RETURN(ExperimentConfig config, LoadConfigWithOverrides(f.experiment));
  if (!f.snapshot.empty()) config.mutable_replay()->set_snapshot_path(f.snapshot);
  CAMRL_RETURN_IF_ERROR(config::Validate(config, /*require_data=*/false).WithContext(f.experiment.config));
  const std::atomic<bool>* stop = InstallStopSignalHandlers();
  replay::ReplayServiceOptions options;
  options.accounting_path = f.accounting;
  CAMRL_ASSIGN_OR_RETURN(auto service, replay::ReplayService::Create(config, options));
  return service->Run(stop);
}

}  // namespace

void AddReplayCommand(CLI::App& app) {
  auto flags = std::make_shared<ReplayFlags>();
  CLI::App* cmd = app.add_subcommand(
      "replay",
      "The replay-buffer service: takes trajectory chunks from actors, answers the learner's sample "
      "requests, publishes stats; snapshots on a period and on SIGINT/SIGTERM or a stop on the control "
      "topic, and restores the snapshot when restarted");
  AddExperimentFlags(cmd, &flags->experiment, /*with_data=*/false);
  cmd->add_option("--snapshot", flags->snapshot,
                  "Snapshot file (overrides replay.snapshot_path): restored at start when it exists");
  cmd->add_option("--accounting", flags->accounting,
                  "JSON file of the per-actor chunk accounting (stored/rejected/discarded/lost), "
                  "rewritten every stats period and at stop");
  cmd->callback([flags] { ExitOnError("replay", RunReplay(*flags)); });
}

}  // namespace camrl::cli
