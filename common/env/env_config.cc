#include "common/env/env_config.h"

#include <algorithm>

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
  const CcsRandomisation& r = config.env().randomise();
  o.scenery.background_prob = r.background_prob();
  o.scenery.face_width_min = r.face_width_min();
  o.scenery.face_width_max = r.face_width_max();
  o.scenery.brightness = r.brightness();
  o.scenery.contrast = r.contrast();
  o.scenery.colour = r.colour();
  // Clamped to one past the bound so a huge value is refused, not wrapped.
  o.scenery.shake_px = static_cast<int>(std::min<std::uint32_t>(r.shake_px(), kMaxShakePx + 1));
  if (o.scenery.Any() && config.env().kind() == "dcs") {
    return InvalidArgumentError("env.randomise: randomises the camera simulators' frames; env.kind is dcs");
  }
  CAMRL_RETURN_IF_ERROR(ValidateSceneryOptions(o.scenery));
  return o;
}

StatusOr<EnvOptions> EvaluationEnvOptionsFromConfig(const ExperimentConfig& config) {
  CAMRL_ASSIGN_OR_RETURN(EnvOptions o, EnvOptionsFromConfig(config));
  o.scenery = SceneryOptions();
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
