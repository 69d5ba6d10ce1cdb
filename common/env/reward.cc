#include "common/env/reward.h"

#include "common/env/enum_names.h"

namespace camrl::env {

namespace {
constexpr EnumName<RewardKind> kRewardKindNames[] = {
    {RewardKind::kPlain, "plain"}, {RewardKind::kClipped, "clipped"}, {RewardKind::kHint, "hint"}};
}  // namespace

StatusOr<RewardKind> ParseRewardKind(const std::string& name) {
  return ParseEnumName(kRewardKindNames, "reward", name);
}
const char* RewardKindName(RewardKind kind) { return EnumNameOf(kRewardKindNames, kind); }

Status ValidateRewardOptions(const RewardOptions& o) {
  if (!(o.e_thres > 0.f && o.e_thres <= 1.f)) {
    return InvalidArgumentError("reward e_thres " + std::to_string(o.e_thres) + " not in (0, 1]");
  }
  if (!(o.a_p >= 0.f)) return InvalidArgumentError("reward a_p must be >= 0");
  if (!(o.a_r >= 0.f)) return InvalidArgumentError("reward a_r must be >= 0");
  return Status::Ok();
}

float ComputeReward(const RewardOptions& o, float error, float previous_error) {
  if (o.kind == RewardKind::kPlain) return 1.f - error;
  float r = error > o.e_thres ? 0.f : 1.f - error / o.e_thres;
  if (o.kind == RewardKind::kHint) {
    if (error > previous_error) r -= o.a_p;
    else if (error < previous_error) r += o.a_r;
  }
  return r;
}

}  // namespace camrl::env
