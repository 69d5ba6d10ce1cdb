// The embedded default deployment: replay, learner and N actors as child processes of this
// executable on this machine (run_plan.h says how they are started).
//
// Every child runs in its own process group with its log in <run_dir>/logs/<role>.log.
// While they run, a progress line (run_progress.h) is redrawn every run.progress_every_s
// from the stats topic. The run ends
//   - when the learner exits 0 (it has sent the stop on the control topic itself): the
//     others get up to run.stop_timeout_s to exit, then SIGTERM / SIGKILL; eval.md is
//     printed; OK;
//   - when a child fails (crash, SIGKILL, non-zero exit), run.restart_policy "on-failure"
//     (the default) starts it again with the same command after restart_backoff_s,
//     doubling per restart of that child, at most run.max_restarts times, and says so on
//     stdout (and "restarts N" in the progress line): the replay restores its snapshot, the
//     learner resumes from its newest checkpoint, an actor takes the newest weights (they
//     are TRANSIENT_LOCAL) and continues the exploration schedule. Past max_restarts, or
//     with "never", every child is stopped (SIGTERM, then SIGKILL after stop_timeout_s)
//     and the error names the child, how it ended and its log, whose last lines go to
//     stderr;
//   - at the end the chunk accounting (run_accounting.h) is printed as one line and
//     written to <run_dir>/accounting.json;
//   - on SIGINT/SIGTERM to `camrl run`: forwarded as SIGTERM to every child, the same
//     stop; Cancelled.
#ifndef CAMRL_TOOLS_RUN_RUN_ORCHESTRATOR_H_
#define CAMRL_TOOLS_RUN_RUN_ORCHESTRATOR_H_

#include <atomic>

#include "tools/run/run_plan.h"
#include "common/status.h"

namespace camrl::cli {

// *signal_number is set (non-zero) by the caller's signal handler.
Status Orchestrate(const RunPlan& plan, const std::atomic<int>* signal_number);

// The end of a run, shared with the in-process supervisor (run_in_process.h): the chunk
// accounting as one line and <run_dir>/accounting.json ...
void ReportRunAccounting(const RunPlan& plan);
// ... and <run_dir>/eval.md printed after "finished in"; NotFound when there is none.
Status PrintEvaluation(const RunPlan& plan, double elapsed_s);

}  // namespace camrl::cli

#endif  // CAMRL_TOOLS_RUN_RUN_ORCHESTRATOR_H_
