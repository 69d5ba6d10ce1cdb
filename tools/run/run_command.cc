// `camrl run`: the embedded default deployment (run_orchestrator.h), or with --in-process
// the same roles as threads of this process (run_in_process.h).
#include <atomic>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include "common/cli/commands.h"
#include "tools/run/run_in_process.h"
#include "tools/run/run_orchestrator.h"
#include "tools/run/run_plan.h"
#include "tools/run/run_process.h"

namespace camrl::cli {
namespace {

std::atomic<int> g_signal{0};  // the signal that asked us to stop; set by the handler only

extern "C" void OnRunSignal(int sig) { g_signal.store(sig); }

struct RunFlags {
  std::string config;
  RunOverrides overrides;
  bool in_process = false;
};

Status RunCommand(const RunFlags& f) {
  CAMRL_ASSIGN_OR_RETURN(std::string exe, SelfExecutable());
  CAMRL_ASSIGN_OR_RETURN(RunPlan plan, MakeRunPlan(f.config, f.overrides, exe));
  // Checked before any child starts: with restarts on, a missing directory would otherwise
  // surface only after every child had used up its restarts.
  if (!plan.synthetic_data && !std::filesystem::is_directory(plan.data_dir)) {
    return NotFoundError(plan.data_dir + ": no such data directory: pass --data DIR (the HPID layout), or "
                         "write one with `camrl dataset synth --out " + plan.data_dir + "`");
  }
  std::signal(SIGINT, OnRunSignal);
  std::signal(SIGTERM, OnRunSignal);
  if (plan.synthetic_data) CAMRL_RETURN_IF_ERROR(EnsureSyntheticData(plan));
  if (g_signal.load() != 0) return CancelledError("stopped before the children started");
  return f.in_process ? RunInProcess(plan, &g_signal) : Orchestrate(plan, &g_signal);
}

}  // namespace

void AddRunCommand(CLI::App& app) {
  auto f = std::make_shared<RunFlags>();
  CLI::App* cmd = app.add_subcommand(
      "run",
      "Start the replay, the learner and N actors on this machine (children of this executable), "
      "show live progress, stop them all cleanly, print the evaluation table");
  cmd->add_option("--config", f->config, "Experiment config, e.g. deploy/configs/default.pbtxt")
      ->required()->check(CLI::ExistingFile);
  cmd->add_option("--actors", f->overrides.actors, "Actor processes (overrides run.actors)")
      ->check(CLI::Range(1, 64));
  cmd->add_option("--data", f->overrides.data,
                  "HPID-layout data directory (overrides data.dir; default with data.synthetic: "
                  "generated into <run-dir>/data)");
  cmd->add_option("--domain", f->overrides.domain, "DDS domain id (overrides domain_id)")
      ->check(CLI::Range(0, 230));
  cmd->add_option("--experiment", f->overrides.experiment, "Experiment name / DDS partition (overrides name)");
  cmd->add_option("--run-dir", f->overrides.run_dir, "Run directory (default runs/<name>)");
  cmd->add_option("--total-updates", f->overrides.total_updates,
                  "Learner updates (overrides learner.total_updates)")->check(CLI::PositiveNumber);
  cmd->add_flag("--in-process", f->in_process,
                "Run the roles as threads of this process, wired through in-process queues instead of DDS "
                "(the same run directory and final table; no restarts, nothing for `camrl monitor`)");
  cmd->callback([f] {
    Status s = RunCommand(*f);
    if (s.code() == StatusCode::kCancelled) {
      std::fprintf(stderr, "camrl run: %s\n", s.message().c_str());
      throw ExitRequest{130};
    }
    ExitOnError("run", s);
  });
}

}  // namespace camrl::cli
