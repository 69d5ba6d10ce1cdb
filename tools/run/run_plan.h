// What `camrl run` decides before starting anything: the effective settings (config plus
// command-line overrides), the run directory, the data directory (generating the built-in
// synthetic data set when the config asks for it), and the exact command line of every
// child, so that all roles agree on domain, experiment, data and run directory.
#ifndef CAMRL_TOOLS_RUN_RUN_PLAN_H_
#define CAMRL_TOOLS_RUN_RUN_PLAN_H_

#include <cstdint>
#include <string>
#include <vector>

#include "common/status.h"
#include "idl/config.pb.h"

namespace camrl::cli {

// Command-line overrides of `camrl run` (unset: empty / negative / zero).
struct RunOverrides {
  int actors = 0;
  std::string data;
  int domain = -1;
  std::string experiment;
  std::string run_dir;
  std::int64_t total_updates = 0;
};

struct RunPlan {
  std::string exe;          // this executable (children are started from it)
  std::string config_path;  // the config file given to `camrl run`
  // The effective config (overrides applied), written by WriteChildConfig into
  // <run_dir>/camrl-run.pbtxt: the file every child reads, so all agree.
  std::string child_config_path;
  ExperimentConfig config;  // effective config (overrides applied, validated)
  std::string run_dir;      // runs/<name> unless overridden
  std::string data_dir;     // HPID-layout directory every child loads
  bool synthetic_data = false;  // data_dir is the generated synthetic set
  int actors = 1;
  std::int64_t total_updates = 0;  // 0 = the config's learner.total_updates
};

// Loads the config (unvalidated), applies the overrides, validates, and picks the directories: data
// from --data, else data.dir, else (data.synthetic) <run_dir>/data; an error naming the
// config when there is none. The replay snapshots to <run_dir>/replay.snapshot unless
// replay.snapshot_path is set, every run.default_snapshot_every_s unless
// replay.snapshot_every_s is set.
StatusOr<RunPlan> MakeRunPlan(const std::string& config_path, const RunOverrides& overrides,
                              const std::string& exe);

// Writes the synthetic set into plan.data_dir unless a complete one with the same
// persons and seed is already there (a marker file is written last). Progress on stdout.
Status EnsureSyntheticData(const RunPlan& plan);

// Writes plan.config as text to plan.child_config_path (creating run_dir).
Status WriteChildConfig(const RunPlan& plan);

// The children's command lines (argv[0] = plan.exe).
std::vector<std::string> ReplayCommand(const RunPlan& plan);
std::vector<std::string> LearnerCommand(const RunPlan& plan);
std::vector<std::string> ActorCommand(const RunPlan& plan, int id);

// <run_dir>/accounting: the replay's accounting JSON and the actors' ledger files
// (run_accounting.h).
std::string AccountingDir(const RunPlan& plan);

// <run_dir>/logs/<role>.log; role "replay", "learner", "actor-0", ...
std::string LogPath(const RunPlan& plan, const std::string& role);

}  // namespace camrl::cli

#endif  // CAMRL_TOOLS_RUN_RUN_PLAN_H_
