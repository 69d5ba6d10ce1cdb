// The simulator the diagnostics under tests/ (camrl_initial_actor_probe, camrl_pin_probe)
// play: `kind` on persons 01-10 of the HPID directory `dir`, default options.
#ifndef CAMRL_TESTS_PROBE_ENV_H_
#define CAMRL_TESTS_PROBE_ENV_H_

#include <memory>
#include <string>

#include "common/data/dataset.h"
#include "common/env/env.h"
#include "common/env/env_data.h"
#include "common/status.h"

namespace camrl::probe {

inline StatusOr<std::unique_ptr<env::Env>> TrainSplitEnv(const std::string& dir, env::EnvKind kind) {
  CAMRL_ASSIGN_OR_RETURN(data::Dataset ds, data::LoadHpid(dir, data::DefaultTrainPersons()));
  CAMRL_ASSIGN_OR_RETURN(std::shared_ptr<const env::EnvData> ed, env::PrepareEnvData(ds));
  return env::MakeEnv(kind, ed);
}

}  // namespace camrl::probe

#endif  // CAMRL_TESTS_PROBE_ENV_H_
