// Person-level k-fold cross-validation of one experiment config (`camrl kfold`): the train
// persons are cut into K folds; each fold, in turn, is held out as the validation split
// (data.val_persons) while the others train, once per seed. What a deployed agent meets
// is a person it never saw, and the spread over folds says how much that figure depends
// on which persons were held out.
#ifndef CAMRL_COMMON_REPORT_KFOLD_H_
#define CAMRL_COMMON_REPORT_KFOLD_H_

#include <string>
#include <vector>

#include "tools/report/catalog.h"
#include "tools/report/report.h"
#include "common/status.h"
#include "idl/config.pb.h"

namespace camrl::report {

// `persons` (sorted ascending first) cut into `folds` contiguous blocks whose sizes differ
// by at most one, the larger ones first: 01-10 in 5 folds is {01,02} {03,04} ... {09,10};
// in 3 folds {01-04} {05-07} {08-10}. The same persons always give the same folds.
// InvalidArgument unless 2 <= folds <= persons.size() (each fold holds one person at least,
// and one fold is left to train on).
StatusOr<std::vector<std::vector<int>>> PersonFolds(std::vector<int> persons, int folds);

struct FoldRun {
  int fold = 0;  // 1-based
  int seed = 1;
  std::vector<int> val_persons;
  Experiment experiment;  // id "<name>-fold<k>-s<seed>"
};

// One experiment per fold and seed (seeds 1..seeds; seed 1 keeps the config's seeds, seed
// s > 1 sets learner, actor and replay seeds as `camrl reproduce` does), each with
// data.train_persons = the other folds and data.val_persons = the fold. `base_label` names
// the config file in the runner's records. InvalidArgument when the config already has
// val_persons, or for bad fold counts.
StatusOr<std::vector<FoldRun>> FoldExperiments(const ExperimentConfig& config, const std::string& base_label,
                                               int folds, int seeds);

// Mean, sample standard deviation (n - 1; 0 for one value), min and max; n = 0 when
// nothing was present.
struct Spread {
  int n = 0;
  double mean = 0, std = 0, min = 0, max = 0;
};
Spread SpreadOf(const std::vector<double>& values);

// The k-fold table in Markdown: one row per fold and seed (held-out persons, validation
// figures, train figures, test figures when present, best update, wall time), then mean,
// std, min and max over the finished runs; `unit_a` / `unit_b` name the two figures
// ("tilt (deg)", "pan (deg)"). Runs without a result show "not run yet".
std::string KfoldMarkdown(const std::vector<FoldRun>& runs, const std::vector<Result>& results,
                          const std::string& unit_a, const std::string& unit_b, const std::string& header);

// The same as one JSON object: {"runs": [{"id", "fold", "seed", "val_persons", "finished",
// "val": [a, b] | null, "train": [a, b] | null, "test": [a, b] | null, "best_update"}],
// "summary": {"val_a": {"n", "mean", "std", "min", "max"}, "val_b", "train_a", "train_b",
// "test_a", "test_b"}}.
std::string KfoldJson(const std::vector<FoldRun>& runs, const std::vector<Result>& results);

}  // namespace camrl::report

#endif  // CAMRL_COMMON_REPORT_KFOLD_H_
