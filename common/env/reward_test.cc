#include "common/env/reward.h"

#include <gtest/gtest.h>

namespace camrl::env {
namespace {

RewardOptions Opt(RewardKind k, float thres = 0.2f, float ap = 0.5f, float ar = 0.2f) {
  RewardOptions o;
  o.kind = k;
  o.e_thres = thres;
  o.a_p = ap;
  o.a_r = ar;
  return o;
}

TEST(Reward, DefaultsAreThePapersChoice) {
  RewardOptions o;
  EXPECT_EQ(o.kind, RewardKind::kHint);
  EXPECT_FLOAT_EQ(o.e_thres, 0.2f);
  EXPECT_FLOAT_EQ(o.a_p, 0.5f);
  EXPECT_FLOAT_EQ(o.a_r, 0.2f);
}

TEST(Reward, PlainIsOneMinusError) {
  EXPECT_FLOAT_EQ(ComputeReward(Opt(RewardKind::kPlain), 0.25f, 0.1f), 0.75f);
  EXPECT_FLOAT_EQ(ComputeReward(Opt(RewardKind::kPlain), 0.f, 0.5f), 1.f);
  EXPECT_FLOAT_EQ(ComputeReward(Opt(RewardKind::kPlain), 1.f, 0.f), 0.f);
}

TEST(Reward, ClippedIsZeroAboveThresholdAndScaledBelow) {
  auto o = Opt(RewardKind::kClipped);
  EXPECT_FLOAT_EQ(ComputeReward(o, 0.3f, 0.3f), 0.f);
  EXPECT_FLOAT_EQ(ComputeReward(o, 0.2f, 0.3f), 0.f);  // 1 - 0.2/0.2
  EXPECT_FLOAT_EQ(ComputeReward(o, 0.05f, 0.3f), 0.75f);
  EXPECT_FLOAT_EQ(ComputeReward(o, 0.f, 0.3f), 1.f);
}

TEST(Reward, ClippedWithThresholdOneEqualsPlain) {
  for (float e : {0.f, 0.1f, 0.37f, 0.99f, 1.f}) {
    EXPECT_FLOAT_EQ(ComputeReward(Opt(RewardKind::kClipped, 1.f), e, 0.5f),
                    ComputeReward(Opt(RewardKind::kPlain), e, 0.5f));
  }
}

TEST(Reward, HintPenalisesGrowthAndRewardsShrinkage) {
  auto o = Opt(RewardKind::kHint);
  EXPECT_FLOAT_EQ(ComputeReward(o, 0.1f, 0.05f), 0.5f - 0.5f);   // worse, inside threshold
  EXPECT_FLOAT_EQ(ComputeReward(o, 0.1f, 0.15f), 0.5f + 0.2f);   // better
  EXPECT_FLOAT_EQ(ComputeReward(o, 0.1f, 0.1f), 0.5f);           // equal: no hint
  EXPECT_FLOAT_EQ(ComputeReward(o, 0.5f, 0.4f), -0.5f);          // worse, outside threshold
  EXPECT_FLOAT_EQ(ComputeReward(o, 0.4f, 0.5f), 0.2f);           // better, outside threshold
  auto o2 = Opt(RewardKind::kHint, 0.4f, 0.3f, 0.1f);
  EXPECT_FLOAT_EQ(ComputeReward(o2, 0.1f, 0.2f), 0.75f + 0.1f);
}

TEST(Reward, ValidationRejectsOutOfRangeOptions) {
  EXPECT_TRUE(ValidateRewardOptions(RewardOptions()).ok());
  EXPECT_FALSE(ValidateRewardOptions(Opt(RewardKind::kClipped, 0.f)).ok());
  EXPECT_FALSE(ValidateRewardOptions(Opt(RewardKind::kClipped, 1.5f)).ok());
  EXPECT_FALSE(ValidateRewardOptions(Opt(RewardKind::kHint, 0.2f, -1.f)).ok());
  EXPECT_FALSE(ValidateRewardOptions(Opt(RewardKind::kHint, 0.2f, 0.5f, -0.1f)).ok());
}

TEST(Reward, KindNamesParseBack) {
  for (RewardKind k : {RewardKind::kPlain, RewardKind::kClipped, RewardKind::kHint}) {
    auto p = ParseRewardKind(RewardKindName(k));
    ASSERT_TRUE(p.ok());
    EXPECT_EQ(*p, k);
  }
  EXPECT_FALSE(ParseRewardKind("sparse").ok());
  EXPECT_EQ(ParseRewardKind("sparse").status().message(), "unknown reward 'sparse' (expected plain, clipped or hint)");
}

}  // namespace
}  // namespace camrl::env
