// The results side of `camrl reproduce`: reads what the runs and baselines produced and
// writes results/<table>.md (the paper's rows beside camrl's, per split, with wall-clock
// times and the paper's qualitative findings checked) and the figures (figures.h).
#ifndef CAMRL_TOOLS_REPORT_REPORT_H_
#define CAMRL_TOOLS_REPORT_REPORT_H_

#include <map>
#include <string>
#include <vector>

#include "tools/report/catalog.h"
#include "tools/report/runner.h"
#include "common/status.h"

namespace camrl::report {

struct SplitResult {
  bool present = false;
  Pair value;
  double mean_final_error = 0, mean_episode_reward = 0;
};

// One experiment's outcome (eval.json + reproduce.json) or one baseline's.
struct Result {
  bool finished = false;
  double wall_s = 0;
  int attempts = 0;
  long long best_update = -1;
  SplitResult train, test;
  SplitResult val;   // present only for a run with data.val_persons
  std::string note;  // why the test split is absent, or the failure
};

// Reads <run_dir>/eval.json and reproduce.json. A missing eval.json is an unfinished result,
// not an error; a malformed one is an error naming the file.
StatusOr<Result> ReadRunResult(const std::string& run_dir);

// Parses one split object of eval.json or `camrl eval --json` (DCS or CCS keys).
StatusOr<SplitResult> ParseSplit(const std::string& json_text, const std::string& source);

struct ReportContext {
  std::string data_dir;
  std::string train_persons, test_persons;  // "01-10", "11-15"
  bool test_present = false;
  std::string command;  // the command that reproduces the table
  int pose_epochs = 100;  // camrl train-pose --epochs for the pose-regression row
  long long max_updates = 0;  // > 0: every run was capped (--max-updates), said at the top
};

// results keyed by experiment id (kRun rows) and by "stay-<env>" / "pose-regression-<env>".
std::string TableMarkdown(const Table& table, const std::map<std::string, Result>& results,
                          const ReportContext& context);

// The Stay and pose-regression rows: runs `exe eval` (and `exe train-pose`) as children,
// caching each result as JSON under <runs_dir>/baselines/. Fills `results`. With
// `compute` false only the cached results are read (nothing runs).
Status RunBaselines(const std::vector<Table>& tables, const RunnerOptions& options,
                    const ReportContext& context, bool compute, std::map<std::string, Result>* results);

// "01-10" for {1..10}; "01,03" otherwise.
std::string PersonsLabel(const std::vector<int>& persons);

}  // namespace camrl::report

#endif  // CAMRL_TOOLS_REPORT_REPORT_H_
