#include <gtest/gtest.h>

#include "common/env/env.h"
#include "common/env/test_env_data.h"

namespace camrl::env {
namespace {

std::unique_ptr<Env> Dcs(int subjects = 3, RewardOptions reward = {}) {
  EnvOptions o;
  o.reward = reward;
  auto env = MakeEnv(EnvKind::kDcs, testing::MakeTestEnvData(subjects), o);
  CAMRL_CHECK(env.ok());
  return std::move(env).value();
}

EnvState DcsAt(int tilt, int pan) {
  EnvState s;
  s.tilt = tilt;
  s.pan = pan;
  return s;
}

TEST(Dcs, EachActionMovesOneGridStep) {
  EnvState s = DcsAt(15, -45);
  EXPECT_EQ(NextState(EnvKind::kDcs, s, Action::Discrete(kDcsStay)).tilt, 15);
  EXPECT_EQ(NextState(EnvKind::kDcs, s, Action::Discrete(kDcsStay)).pan, -45);
  EXPECT_EQ(NextState(EnvKind::kDcs, s, Action::Discrete(kDcsTiltDown)).tilt, 0);
  EXPECT_EQ(NextState(EnvKind::kDcs, s, Action::Discrete(kDcsTiltUp)).tilt, 30);
  EXPECT_EQ(NextState(EnvKind::kDcs, s, Action::Discrete(kDcsPanDown)).pan, -60);
  EXPECT_EQ(NextState(EnvKind::kDcs, s, Action::Discrete(kDcsPanUp)).pan, -30);
  EXPECT_EQ(NextState(EnvKind::kDcs, s, Action::Discrete(kDcsPanUp)).tilt, 15);
  // The grid is uneven in tilt: 30 -> 60 and -30 -> -60 are single steps.
  EXPECT_EQ(NextState(EnvKind::kDcs, DcsAt(30, 0), Action::Discrete(kDcsTiltUp)).tilt, 60);
  EXPECT_EQ(NextState(EnvKind::kDcs, DcsAt(-30, 0), Action::Discrete(kDcsTiltDown)).tilt, -60);
}

TEST(Dcs, MovesOffTheGridAreIgnored) {
  EXPECT_EQ(NextState(EnvKind::kDcs, DcsAt(60, 0), Action::Discrete(kDcsTiltUp)).tilt, 60);
  EXPECT_EQ(NextState(EnvKind::kDcs, DcsAt(-60, 0), Action::Discrete(kDcsTiltDown)).tilt, -60);
  EXPECT_EQ(NextState(EnvKind::kDcs, DcsAt(0, 90), Action::Discrete(kDcsPanUp)).pan, 90);
  EXPECT_EQ(NextState(EnvKind::kDcs, DcsAt(0, -90), Action::Discrete(kDcsPanDown)).pan, -90);
}

TEST(Dcs, ErrorMatchesHandComputedValues) {
  EXPECT_FLOAT_EQ(DcsError(0, 0), 0.f);
  EXPECT_FLOAT_EQ(DcsError(60, 90), 1.f);
  EXPECT_FLOAT_EQ(DcsError(-60, 0), 0.5f);
  EXPECT_FLOAT_EQ(DcsError(30, -45), (0.25f + 0.25f) / 2);
  EXPECT_FLOAT_EQ(DcsError(15, 30), (1.f / 16 + 1.f / 9) / 2);
}

TEST(Dcs, ObservationIsTheFaceOfTheCurrentPoseAndTensorIsMeanSubtracted) {
  auto env = Dcs();
  env->Reset(42);
  std::vector<std::uint8_t> frame(kFrameBytes);
  std::vector<float> tensor(kFrameBytes);
  for (int k = 0; k < 10; ++k) {
    env->Observe(frame.data(), tensor.data());
    const EnvState& s = env->state();
    int t = 0, p = 0;
    while (kDcsTilts[t] != s.tilt) ++t;
    while (kDcsPans[p] != s.pan) ++p;
    EXPECT_EQ(frame[0], s.subject);
    EXPECT_EQ(frame[kFrameBytes - 2], t * 16);
    EXPECT_EQ(frame[kFrameBytes - 1], p * 16);
    EXPECT_FLOAT_EQ(tensor[1], t * 16 - 114.f);
    EXPECT_FLOAT_EQ(tensor[2], p * 16 - 131.f);
    env->Step(Action::Discrete(k % 5));
  }
}

TEST(Dcs, StepReportsRewardOfTheNewErrorAndEndsAfter50Steps) {
  RewardOptions plain;
  plain.kind = RewardKind::kPlain;
  auto env = Dcs(2, plain);
  env->Reset(7);
  EXPECT_EQ(env->episode_length(), 50);
  for (int t = 1; t <= 50; ++t) {
    StepResult r = env->Step(Action::Discrete(kDcsPanUp));
    EXPECT_FLOAT_EQ(r.error, DcsError(env->state().tilt, env->state().pan));
    EXPECT_FLOAT_EQ(r.reward, 1.f - r.error);
    EXPECT_EQ(r.done, t == 50) << t;
    EXPECT_EQ(env->state().step, t);
  }
  EXPECT_EQ(env->state().pan, 90);
}

TEST(Dcs, HintRewardSeesTheErrorBeforeTheFirstAction) {
  auto env = Dcs(1);  // hint, 0.2 / 0.5 / 0.2
  for (std::uint64_t seed = 0;; ++seed) {
    env->Reset(seed);
    if (env->state().tilt == 15 && env->state().pan == 0) break;
  }
  // (15, 0): e = 1/32; moving to (0, 0): e = 0, clipped 1, plus a_r.
  StepResult r = env->Step(Action::Discrete(kDcsTiltDown));
  EXPECT_FLOAT_EQ(r.error, 0.f);
  EXPECT_FLOAT_EQ(r.reward, 1.2f);
  r = env->Step(Action::Discrete(kDcsStay));
  EXPECT_FLOAT_EQ(r.reward, 1.0f);
  r = env->Step(Action::Discrete(kDcsPanUp));  // e = 1/72 grows
  EXPECT_FLOAT_EQ(r.reward, 1.f - (1.f / 72) / 0.2f - 0.5f);
}

TEST(Dcs, ResetIsAFunctionOfTheSeedAndCoversTheGrid) {
  auto a = Dcs(), b = Dcs();
  int tilt_count[7] = {}, subject_count[3] = {};
  for (std::uint64_t seed = 0; seed < 2100; ++seed) {
    a->Reset(seed);
    b->Reset(seed);
    EXPECT_EQ(a->state().tilt, b->state().tilt);
    EXPECT_EQ(a->state().pan, b->state().pan);
    EXPECT_EQ(a->state().subject, b->state().subject);
    int t = 0;
    while (kDcsTilts[t] != a->state().tilt) ++t;
    ++tilt_count[t];
    ++subject_count[a->state().subject];
  }
  for (int c : tilt_count) EXPECT_NEAR(c, 300, 60);
  for (int c : subject_count) EXPECT_NEAR(c, 700, 100);
}

TEST(Dcs, MakeEnvRejectsBadOptionsAndMissingData) {
  EnvOptions bad;
  bad.reward.e_thres = 0;
  EXPECT_FALSE(MakeEnv(EnvKind::kDcs, testing::MakeTestEnvData(1), bad).ok());
  EXPECT_FALSE(MakeEnv(EnvKind::kDcs, nullptr).ok());
  auto no_dcs = std::make_shared<EnvData>(*testing::MakeTestEnvData(1));
  no_dcs->has_dcs = false;
  EXPECT_FALSE(MakeEnv(EnvKind::kDcs, no_dcs).ok());
}

TEST(EnvKind, NamesParseBackAndDescribeTheActionSpace) {
  for (EnvKind k : {EnvKind::kDcs, EnvKind::kCcs, EnvKind::kCcsCont}) {
    auto p = ParseEnvKind(EnvKindName(k));
    ASSERT_TRUE(p.ok());
    EXPECT_EQ(*p, k);
  }
  EXPECT_FALSE(ParseEnvKind("ccs_cont").ok());
  EXPECT_EQ(ParseEnvKind("ccs_cont").status().message(), "unknown env 'ccs_cont' (expected dcs, ccs or ccs-cont)");
  EXPECT_EQ(NumDiscreteActions(EnvKind::kDcs), 5);
  EXPECT_EQ(NumDiscreteActions(EnvKind::kCcs), 7);
  EXPECT_EQ(ContinuousActionDims(EnvKind::kCcsCont), 3);
  EXPECT_EQ(DefaultEpisodeLength(EnvKind::kCcsCont), 100);
}

}  // namespace
}  // namespace camrl::env
