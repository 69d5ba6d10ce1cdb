// The learner's data splits, loaded once at start-up: the validation split
// (data.val_persons) drives model selection when there is one, else the train split
// (data.train_persons) does, as in the paper; the test split (data.test_persons) is only
// evaluated in the final table, and may be absent (the real data set lacks persons 11-15):
// that is reported in `test_note`, never skipped silently.
#ifndef CAMRL_LEARNER_SPLITS_H_
#define CAMRL_LEARNER_SPLITS_H_

#include <memory>
#include <string>

#include "common/env/env_data.h"
#include "common/status.h"
#include "idl/config.pb.h"

namespace camrl::learner {

struct Splits {
  std::shared_ptr<const env::EnvData> train;
  std::shared_ptr<const env::EnvData> test;  // null when absent
  std::shared_ptr<const env::EnvData> val;   // null when data.val_persons is empty
  std::string train_persons;                 // "01-10" (FormatPersonList)
  std::string test_persons;
  std::string val_persons;                   // "" without a validation split
  std::string test_note;                     // why `test` is null; "" when loaded
};

// Loads both splits from `data_dir` with the images env.kind needs (DCS: face crops; CCS:
// the 35 CCS scenes). Errors name the directory and what is missing; a train split with
// none of its persons present is an error, and so is a validation split lacking any one of
// its persons (it selects the model); a test split with none present is a note.
StatusOr<Splits> LoadSplits(const ExperimentConfig& config, const std::string& data_dir);

}  // namespace camrl::learner

#endif  // CAMRL_LEARNER_SPLITS_H_
