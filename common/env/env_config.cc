#include "common/env/env_config.h"

#include "common/env/reward.h"

namespace camrl::env {

StatusOr<EnvOptions> EnvOptionsFromConfig(const ExperimentConfig& config) {
  EnvOptions o;
  StatusOr<RewardKind> reward = ParseRewardKind(config.env().reward());
  if (!reward.ok()) return reward.status().WithContext("env.reward");
  o.reward.kind = *reward;
  o.reward.e_thres = config.env().e_thres();
  o.reward.a_p = config.env().a_p();
  o.reward.a_r = config.env().a_r();
  o.max_continuous_action = NoisyActionBound(config.actor().clip_noisy_action());
  o.round_to_nearest = config.env().continuous_rounding() == "nearest";
  Status s = ValidateRewardOptions(o.reward);
  if (!s.ok()) return s.WithContext("env");
  return o;
}

StatusOr<EnvDataOptions> EnvDataOptionsFromConfig(const ExperimentConfig& config) {
  EnvDataOptions o;
  o.dcs = config.env().kind() == "dcs";
  o.ccs = !o.dcs;
  StatusOr<FaceCentre> centre = ParseFaceCentre(config.env().face_centre());
  if (!centre.ok()) return centre.status().WithContext("env.face_centre");
  o.face_centre = *centre;
  return o;
}

}  // namespace camrl::env
