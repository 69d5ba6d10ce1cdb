// The simulators' options from a config's env.* (and the actor's noisy-action bound), in
// one place, so the actors step exactly the simulator the learner evaluates on.
#ifndef CAMRL_COMMON_ENV_ENV_CONFIG_H_
#define CAMRL_COMMON_ENV_ENV_CONFIG_H_

#include "common/env/env.h"
#include "common/env/env_data.h"
#include "common/status.h"
#include "idl/config.pb.h"

namespace camrl::env {

// Reward and dynamics options of the config (env.*; actor.clip_noisy_action for the bound a
// continuous action is clamped to). Errors name the field.
StatusOr<EnvOptions> EnvOptionsFromConfig(const ExperimentConfig& config);

// The options the learner evaluates with: EnvOptionsFromConfig without env.randomise, so
// model selection and the final table run on the paper's frames whatever the actors train on.
StatusOr<EnvOptions> EvaluationEnvOptionsFromConfig(const ExperimentConfig& config);

// The simulators' data options of the config: the images env.kind needs and env.face_centre.
StatusOr<EnvDataOptions> EnvDataOptionsFromConfig(const ExperimentConfig& config);

}  // namespace camrl::env

#endif  // CAMRL_COMMON_ENV_ENV_CONFIG_H_
