// What the role commands (`camrl replay`, `camrl learner`, `camrl actor`) share: the flags
// that pick and override an experiment config, and the SIGINT/SIGTERM stop flag.
#ifndef CAMRL_COMMON_CLI_EXPERIMENT_FLAGS_H_
#define CAMRL_COMMON_CLI_EXPERIMENT_FLAGS_H_

#include <atomic>
#include <string>

#include <CLI/CLI.hpp>

#include "common/config/config.h"
#include "common/status.h"

namespace camrl::cli {

struct ExperimentFlags {
  std::string config;      // --config FILE (required)
  int domain = -1;         // --domain N overrides domain_id (-1: keep)
  std::string experiment;  // --experiment NAME overrides name ("": keep)
  std::string data;        // --data DIR overrides data.dir ("": keep; only with_data)
};

// Adds --config, --domain, --experiment and, when `with_data`, --data to `cmd`.
void AddExperimentFlags(CLI::App* cmd, ExperimentFlags* flags, bool with_data);

// Loads flags.config and applies the overrides. Not validated: the caller applies its own
// overrides, then calls config::Validate (so a config without data.dir works with --data).
StatusOr<ExperimentConfig> LoadConfigWithOverrides(const ExperimentFlags& flags);

// Installs SIGINT and SIGTERM handlers that set the returned flag (a signal handler can
// only reach a static, hence the one global behind this). Idempotent.
const std::atomic<bool>* InstallStopSignalHandlers();

}  // namespace camrl::cli

#endif  // CAMRL_COMMON_CLI_EXPERIMENT_FLAGS_H_
