// The network architecture a config asks for: learner.activation, learner.regularisation and
// learner.dropout as nn::TrunkOptions. The learner builds its networks from it and every
// actor its local copy, so both read the config the same way and their weights always fit.
#ifndef CAMRL_COMMON_CONFIG_TRUNK_OPTIONS_H_
#define CAMRL_COMMON_CONFIG_TRUNK_OPTIONS_H_

#include "common/nn/trunk.h"
#include "common/status.h"
#include "idl/config.pb.h"

namespace camrl::config {

// InvalidArgument naming the field and the values it takes when one is unknown.
StatusOr<nn::TrunkOptions> TrunkOptionsFromConfig(const LearnerConfig& learner);

}  // namespace camrl::config

#endif  // CAMRL_COMMON_CONFIG_TRUNK_OPTIONS_H_
