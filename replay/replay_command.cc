// `camrl replay --config FILE [--domain N] [--experiment NAME] [--accounting FILE]
// [--status-every S]`: the replay-buffer service.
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
  double status_every_s = 30;
};

Status RunReplay(const ReplayFlags& f) {
  // Overrides first, then validation; the replay reads no images, so data.dir may be empty.
  CAMRL_ASSIGN_OR_RETURN(ExperimentConfig config, LoadConfigWithOverrides(f.experiment));
  if (!f.snapshot.empty()) config.mutable_replay()->set_snapshot_path(f.snapshot);
  CAMRL_RETURN_IF_ERROR(config::Validate(config, /*require_data=*/false).WithContext(f.experiment.config));
  const std::atomic<bool>* stop = InstallStopSignalHandlers();
  replay::ReplayServiceOptions options;
  options.accounting_path = f.accounting;
  options.status_every = std::chrono::milliseconds(static_cast<long long>(f.status_every_s * 1000));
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
  cmd->add_option("--status-every", flags->status_every_s,
                  "Seconds between status lines on stdout: table size, inserted, sampled, and the staging "
                  "queue now and at most since the previous line (default 30; 0 = none)")
      ->check(CLI::Range(0.0, 86400.0));
  cmd->callback([flags] { ExitOnError("replay", RunReplay(*flags)); });
}

}  // namespace camrl::cli
