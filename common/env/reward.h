// The paper's rewards, computed from the error e_t after action t and
// the error e_{t-1} before it.
//   plain:   r = 1 - e_t
//   clipped: r = 0 if e_t > e_thres, else 1 - e_t / e_thres   (plain == clipped, e_thres 1)
//   hint:    r = clipped + h_t,  h_t = -a_p if e_t > e_{t-1}, +a_r if e_t < e_{t-1}, else 0
#ifndef CAMRL_COMMON_ENV_REWARD_H_
#define CAMRL_COMMON_ENV_REWARD_H_

#include <string>

#include "common/status.h"

namespace camrl::env {

enum class RewardKind { kPlain, kClipped, kHint };

struct RewardOptions {
  RewardKind kind = RewardKind::kHint;  // the paper's best
  float e_thres = 0.2f;  // clipped/hint: error above which the base reward is 0; in (0, 1]
  float a_p = 0.5f;      // hint: penalty when the error grows (a_p > a_r, or oscillating pays)
  float a_r = 0.2f;      // hint: bonus when the error shrinks
};

// "plain" | "clipped" | "hint".
StatusOr<RewardKind> ParseRewardKind(const std::string& name);
const char* RewardKindName(RewardKind kind);
// InvalidArgument when e_thres is not in (0, 1] or a_p / a_r are negative.
Status ValidateRewardOptions(const RewardOptions& options);

// REQUIRES: ValidateRewardOptions(options).ok().
float ComputeReward(const RewardOptions& options, float error, float previous_error);

}  // namespace camrl::env

#endif  // CAMRL_COMMON_ENV_REWARD_H_
