// The final evaluation table of a run (the paper's Table 4 for DCS, Table 5 for CCS): the
// learned agent of the best checkpoint beside Stay, on the train split, the validation split
// when the run has one, and the test split when present; below it the same per person and
// per initial-pose region. Written to eval.md (Markdown) and eval.json (machine-readable).
#ifndef CAMRL_LEARNER_EVAL_REPORT_H_
#define CAMRL_LEARNER_EVAL_REPORT_H_

#include <cstdint>
#include <optional>
#include <string>

#include "common/env/evaluate.h"

namespace camrl::learner {

struct MethodEval {
  std::string method;                     // "DDQN hint", "Stay", ...
  std::optional<env::EvalResult> train;
  std::optional<env::EvalResult> test;    // nullopt when the test split is absent
  std::optional<env::EvalResult> val;     // nullopt without a validation split
};

struct EvalReport {
  env::EnvKind kind = env::EnvKind::kDcs;
  std::string train_persons;  // "01-08"
  std::string test_persons;   // "09-10"
  std::string val_persons;    // "" without a validation split
  std::string test_note;      // why the test columns are empty ("" when evaluated)
  std::string checkpoint;     // the checkpoint evaluated (best.ckpt)
  std::int64_t best_update = 0;
  MethodEval learned;
  MethodEval stay;
};

// "DDQN hint", "DDPG clipped": the paper's method names.
std::string MethodName(const std::string& algorithm, const std::string& reward);

// A Markdown table: | Method | Train tilt (deg) | Train pan (deg) | Test tilt | Test pan |
// (position/zoom in pixels for CCS; Val columns between train and test when the run has a
// validation split), Stay first, then the learned agent; "n/a" for a missing split, with
// the note below the table. Then two more tables, per person and per initial-pose region
// of each split, Stay beside the learned agent.
std::string EvalReportMarkdown(const EvalReport& report);

// One JSON object: {"env", "checkpoint", "best_update", "train_persons", "test_persons",
// "test_note", "learned": {"method", "train": {...}, "test": {...} | null,
// "val": {...} | null}, "stay": {...}, "val_persons"} where each split object holds
// "episodes", "tilt_error_deg" and "pan_error_deg" (DCS) or "position_error_px" and
// "zoom_error_px" (CCS), "mean_error", "mean_final_error", "mean_episode_reward",
// "per_person" and "per_region" (as in env::EvalResultJson). "val_persons" is "" without
// a validation split.
std::string EvalReportJson(const EvalReport& report);

}  // namespace camrl::learner

#endif  // CAMRL_LEARNER_EVAL_REPORT_H_
