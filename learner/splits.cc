#include "learner/splits.h"

#include <algorithm>

#include "common/config/config.h"
#include "common/data/dataset.h"
#include "common/env/env_config.h"
#include "learner/learner_core.h"

namespace camrl::learner {
namespace {

struct Loaded {
  std::shared_ptr<const env::EnvData> data;
  Status status;
  bool absent = false;  // none of the persons has a folder in the directory
};

Loaded LoadOne(const std::string& dir, const std::vector<int>& persons, const env::EnvDataOptions& prep) {
  StatusOr<data::Dataset> dataset = data::LoadHpid(dir, persons, env::LoadOptionsFor(prep));
  if (!dataset.ok()) {
    return {nullptr, dataset.status(), dataset.status().code() == StatusCode::kFailedPrecondition};
  }
  StatusOr<std::shared_ptr<const env::EnvData>> data = env::PrepareEnvData(*dataset, prep);
  if (!data.ok()) return {nullptr, data.status()};
  return {std::move(data).value(), Status::Ok()};
}

}  // namespace

StatusOr<Splits> LoadSplits(const ExperimentConfig& config, const std::string& data_dir) {
  if (data_dir.empty()) return InvalidArgumentError("data.dir is empty (give --data DIR)");
  CAMRL_RETURN_IF_ERROR(EnvKindFromConfig(config).status());
  CAMRL_ASSIGN_OR_RETURN(env::EnvDataOptions prep, env::EnvDataOptionsFromConfig(config));
  Splits splits;
  const std::vector<int> train = config::TrainPersons(config);
  const std::vector<int> test = config::TestPersons(config);
  splits.train_persons = data::FormatPersonList(train);
  splits.test_persons = data::FormatPersonList(test);

  Loaded t = LoadOne(data_dir, train, prep);
  if (!t.status.ok()) return t.status.WithContext("train split (persons " + splits.train_persons + ")");
  splits.train = std::move(t.data);

  std::vector<int> val = config::ValPersons(config);
  std::sort(val.begin(), val.end());
  if (!val.empty()) {
    splits.val_persons = data::FormatPersonList(val);
    Loaded v = LoadOne(data_dir, val, prep);
    if (!v.status.ok()) return v.status.WithContext("validation split (persons " + splits.val_persons + ")");
    if (v.data->persons != val) {
      std::vector<int> missing;
      for (int p : val) {
        if (std::find(v.data->persons.begin(), v.data->persons.end(), p) == v.data->persons.end()) missing.push_back(p);
      }
      return NotFoundError("validation split (persons " + splits.val_persons + "): persons " +
                           data::FormatPersonList(missing) + " not found in " + data_dir);
    }
    splits.val = std::move(v.data);
  }

  if (test.empty()) {
    splits.test_note = "no test persons configured";
    return splits;
  }
  Loaded s = LoadOne(data_dir, test, prep);
  if (s.absent) {
    // None of the test persons is present (e.g. the real HPID without 11-15).
    splits.test_note = "persons " + splits.test_persons + " not found in " + data_dir + ", not evaluated";
  } else if (!s.status.ok()) {
    return s.status.WithContext("test split (persons " + splits.test_persons + ")");
  } else {
    splits.test = std::move(s.data);
  }
  return splits;
}

}  // namespace camrl::learner
