#include "common/cli/experiment_flags.h"

#include <csignal>

#include "common/transport/dds_config.h"

namespace camrl::cli {
namespace {

std::atomic<bool> g_stop_requested{false};
static_assert(std::atomic<bool>::is_always_lock_free, "set from a signal handler");

extern "C" void OnStopSignal(int) { g_stop_requested.store(true); }

}  // namespace

void AddExperimentFlags(CLI::App* cmd, ExperimentFlags* flags, bool with_data) {
  cmd->add_option("--config", flags->config, "Experiment config (protobuf text format)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--domain", flags->domain, "DDS domain id (overrides domain_id)")
      ->check(CLI::Range(0, 230));
  cmd->add_option("--experiment", flags->experiment,
                  "Experiment name / DDS partition (overrides name)");
  if (with_data) {
    cmd->add_option("--data", flags->data, "HPID-layout data directory (overrides data.dir)");
  }
}

StatusOr<ExperimentConfig> LoadConfigWithOverrides(const ExperimentFlags& flags) {
  CAMRL_ASSIGN_OR_RETURN(ExperimentConfig config, config::LoadConfigUnvalidated(flags.config));
  if (flags.domain >= 0) config.set_domain_id(static_cast<std::uint32_t>(flags.domain));
  if (!flags.experiment.empty()) config.set_name(flags.experiment);
  if (!flags.data.empty()) config.mutable_data()->set_dir(flags.data);
  // The experiment's DDS Security switch, before any participant exists.
  if (config.security().enabled()) transport::EnableDdsSecurity(config.security().dir());
  return config;
}

const std::atomic<bool>* InstallStopSignalHandlers() {
  struct sigaction sa {};
  sa.sa_handler = OnStopSignal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  return &g_stop_requested;
}

}  // namespace camrl::cli
