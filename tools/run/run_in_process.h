// `camrl run --in-process`: the replay, the learner and N actors as threads of this process,
// their ports wired through the in-process hub (common/transport/inproc_hub.h) instead of
// DDS. The same config, overrides and run directory as `camrl run` (run_plan.h): metrics.csv,
// TensorBoard, checkpoints, best.ckpt, eval.md / eval.json, services.csv, accounting.json, and
// the same progress line and final table. What differs: one process, so no restarts (a role
// that fails stops the run, naming it), no DDS (nothing for `camrl monitor` to see), and the
// learner's output goes to <run_dir>/logs/learner.log, and the actors and the replay print
// only their final lines.
// run.lockstep gives the same losses and table as over DDS for the same seeds.
#ifndef CAMRL_COMMON_CLI_RUN_IN_PROCESS_H_
#define CAMRL_COMMON_CLI_RUN_IN_PROCESS_H_

#include <atomic>

#include "tools/run/run_plan.h"
#include "common/status.h"

namespace camrl::cli {

// *signal_number is set (non-zero) by the caller's signal handler: every role stops, the
// learner checkpoints; Cancelled.
Status RunInProcess(const RunPlan& plan, const std::atomic<int>* signal_number);

}  // namespace camrl::cli

#endif  // CAMRL_COMMON_CLI_RUN_IN_PROCESS_H_
