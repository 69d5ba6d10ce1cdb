// `camrl replay --config FILE [--domain N] [--experiment NAME]`: the replay-buffer service.
#include <csignal>

#include <atomic>

#include "common/cli/commands.h"
#include "common/config/config.h"
#include "replay/replay_service.h"

namespace camrl::cli {
namespace {

// Set by SIGINT/SIGTERM; the one global here, because a signal handler can touch nothing else.
std::atomic<bool> g_stop{false};
void OnSignal(int) { g_stop.store(true); }

struct ReplayFlags {
  std::string config;
  int domain = -1;
  std::string experiment;
};

Status RunReplay(const ReplayFlags& f) {
  // Overrides first, then validation; the replay reads no images, so data.dir may be empty.
  CAMRL_ASSIGN_OR_RETURN(ExperimentConfig config, config::LoadConfigUnvalidated(f.config));
  if (f.domain >= 0) config.set_domain_id(static_cast<std::uint32_t>(f.domain));
  if (!f.experiment.empty()) config.set_name(f.experiment);
  CAMRL_RETURN_IF_ERROR(config::Validate(config, /*require_data=*/false).WithContext(f.config));
  std::signal(SIGINT, OnSignal);
  std::signal(SIGTERM, OnSignal);
  CAMRL_ASSIGN_OR_RETURN(auto service, replay::ReplayService::Create(config));
  return service->Run(&g_stop);
}

}  // namespace

void AddReplayCommand(CLI::App& app) {
  auto flags = std::make_shared<ReplayFlags>();
  CLI::App* cmd = app.add_subcommand(
      "replay",
      "The replay-buffer service: takes trajectory chunks from actors, answers the learner's sample "
      "requests, publishes stats; stops on SIGINT/SIGTERM or a stop on the control topic");
  cmd->add_option("--config", flags->config, "Experiment config (protobuf text format)")->required();
  cmd->add_option("--domain", flags->domain, "DDS domain id (overrides domain_id)")->check(CLI::Range(0, 230));
  cmd->add_option("--experiment", flags->experiment, "Experiment name = DDS partition (overrides name)");
  cmd->callback([flags] { ExitOnError("replay", RunReplay(*flags)); });
}

}  // namespace camrl::cli
