// Runs the experiments of a catalog (catalog.h) through the real system: each one is a
// `camrl run` child (replay, learner, actors over DDS) in its own run directory, up to
// `jobs` at once. Resumable: an experiment whose run directory records it finished is
// skipped; an unfinished one is started again with the same command, and the learner
// resumes from its newest valid checkpoint. Wall-clock time is summed over attempts.
#ifndef CAMRL_TOOLS_REPORT_RUNNER_H_
#define CAMRL_TOOLS_REPORT_RUNNER_H_

#include <atomic>
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include "tools/report/catalog.h"
#include "common/status.h"

namespace camrl::report {

struct RunnerOptions {
  std::string exe;        // the camrl executable
  std::string data_dir;   // HPID layout (real or synthetic)
  std::string runs_dir;   // one sub-directory per experiment id
  // Finished experiments' small files (eval.json, eval.md, metrics.csv, reproduce.json,
  // experiment.pbtxt) are copied to <archive_dir>/<id>/, meant to be committed: an archived
  // experiment counts as finished even when runs_dir is gone (a new machine). "" = none.
  std::string archive_dir;
  int jobs = 1;
  // > 0: learner.threads of every run whose config leaves it on auto, so that `jobs` runs
  // at once share the cores instead of each taking them all. A thread count changes only
  // float rounding, so it is not part of what makes a finished run current.
  int learner_threads = 0;
  int domain_base = 100;  // experiment k of the list uses domain domain_base + k (<= 230)
  std::int64_t max_updates = 0;  // > 0 caps every run's budget (smoke tests only)
  double status_every_s = 30;    // period of the progress line
  FILE* out = stdout;
  const std::atomic<int>* stop = nullptr;  // non-zero: stop the children, keep what is done
};

// <runs_dir>/<id>/reproduce.json: what the runner knows of one experiment.
struct RunRecord {
  bool finished = false;
  double wall_s = 0;  // summed over attempts, updated while running
  int attempts = 0;
  std::string last_error;
};
RunRecord ReadRecord(const std::string& run_dir);

// Where experiment e's finished files are: its run directory when that records it finished
// with e's current config, else its archive directory when that does, else the run
// directory. A finished run whose config differs from the catalog's (the catalog changed
// since) does not count: it runs again.
std::string ResultDir(const RunnerOptions& options, const Experiment& e);
// The directory holding e's finished result with its current config (the run directory,
// else the archive), or "" when neither does: what the tables and figures may show.
std::string CurrentResultDir(const RunnerOptions& options, const Experiment& e);
// "" when <dir>/experiment.pbtxt ran e as the catalog says now (domain, data path, restart
// policy and security aside), else the first block that differs ("env", "learner", ...).
std::string ConfigDifference(const Experiment& e, const RunnerOptions& options, const std::string& dir);
Status WriteRecord(const std::string& run_dir, const RunRecord& record);
// When e's run directory holds a run (finished or not) made with another config than the
// catalog's, renames it to <run_dir>.stale (replacing an older one), so the experiment
// starts afresh instead of resuming the old config's checkpoints and replay snapshot.
// Returns what it did ("" when nothing was stale).
StatusOr<std::string> SetAsideStaleRun(const Experiment& e, const RunnerOptions& options);

// The config an experiment runs with: its catalog config with the data dir, the domain and
// the budget cap applied. Written to <run_dir>/experiment.pbtxt.
ExperimentConfig EffectiveConfig(const Experiment& e, const RunnerOptions& options, int domain);

// Runs every experiment of `experiments` not yet finished. Experiments that fail are
// reported (with the tail of their log) and left unfinished; the others go on. Returns
// an error only when nothing could be started (bad options) or when stopped; the caller
// reads the records to see what finished.
Status RunExperiments(const std::vector<const Experiment*>& experiments, const RunnerOptions& options);

// True when every person of `persons` has a PersonNN directory in data_dir.
bool PersonsPresent(const std::string& data_dir, const std::vector<int>& persons);

}  // namespace camrl::report

#endif  // CAMRL_TOOLS_REPORT_RUNNER_H_
