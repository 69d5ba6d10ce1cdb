#include "common/env/vec_env.h"

#include <gtest/gtest.h>

#include "common/env/test_env_data.h"

namespace camrl::env {
namespace {

TEST(VecEnv, WritesEveryObservationIntoTheCallersBatch) {
  auto vec = VecEnv::Create(EnvKind::kDcs, testing::MakeTestEnvData(3), {}, 4, 5).value();
  std::vector<std::uint8_t> frames(4 * kFrameBytes, 255);
  std::vector<float> tensors(4 * kFrameBytes, -1000.f);
  std::vector<EnvState> states(4);
  ObservationBatch out{frames.data(), tensors.data(), states.data()};
  vec->Reset(out);
  for (int i = 0; i < 4; ++i) {
    std::vector<std::uint8_t> expect(kFrameBytes);
    vec->env(i).Observe(expect.data(), nullptr);
    EXPECT_TRUE(std::equal(expect.begin(), expect.end(), frames.begin() + i * kFrameBytes));
    EXPECT_FLOAT_EQ(tensors[i * kFrameBytes + 2], frames[i * kFrameBytes + 2] - 131.f);
    EXPECT_EQ(states[i].tilt, vec->env(i).state().tilt);
  }
}

TEST(VecEnv, AutoResetsAtEpisodeEndAndReportsTheFinalState) {
  auto vec = VecEnv::Create(EnvKind::kCcs, testing::MakeTestEnvData(2), {}, 3, 1).value();
  const int n = vec->size();
  std::vector<std::uint8_t> frames(n * kFrameBytes), finals(n * kFrameBytes);
  std::vector<EnvState> states(n), final_states(n);
  std::vector<StepResult> results(n);
  std::vector<Action> actions(n, Action::Discrete(kCcsZoomIn));
  ObservationBatch out{frames.data(), nullptr, states.data()};
  StepBatch step{results.data(), final_states.data(), finals.data()};
  vec->Reset(out);
  for (int t = 1; t <= 100; ++t) {
    vec->Step(actions.data(), out, step);
    for (int i = 0; i < n; ++i) {
      ASSERT_EQ(results[i].done, t == 100);
      EXPECT_EQ(final_states[i].step, t);
      if (t >= 13) {
        EXPECT_EQ(final_states[i].z, 64);  // zoomed in all the way by step 13
      }
      // At t == 100 the observation is the new episode's.
      EXPECT_EQ(states[i].step, t == 100 ? 0 : t);
    }
  }
}

// The test images encode (subject, tilt index, pan index) in every pixel.
void ExpectFrameShows(const std::uint8_t* frame, const EnvState& s) {
  int t = 0, p = 0;
  while (kDcsTilts[t] != s.tilt) ++t;
  while (kDcsPans[p] != s.pan) ++p;
  EXPECT_EQ(frame[0], s.subject);
  EXPECT_EQ(frame[1], t * 16);
  EXPECT_EQ(frame[2], p * 16);
}

TEST(VecEnv, FinalFrameIsTheLastObservationAndTheBatchShowsTheNewEpisode) {
  auto vec = VecEnv::Create(EnvKind::kDcs, testing::MakeTestEnvData(3), {}, 4, 9).value();
  const int n = vec->size();
  std::vector<std::uint8_t> frames(n * kFrameBytes), finals(n * kFrameBytes, 0);
  std::vector<EnvState> states(n), final_states(n);
  std::vector<StepResult> results(n);
  std::vector<Action> actions(n, Action::Discrete(kDcsPanUp));
  ObservationBatch out{frames.data(), nullptr, states.data()};
  vec->Reset(out);
  for (int t = 1; t <= 50; ++t) vec->Step(actions.data(), out, {results.data(), final_states.data(), finals.data()});
  for (int i = 0; i < n; ++i) {
    ASSERT_TRUE(results[i].done);
    EXPECT_EQ(final_states[i].pan, 90);  // 50 pan-ups end at the grid edge
    ExpectFrameShows(&finals[i * kFrameBytes], final_states[i]);
    ExpectFrameShows(&frames[i * kFrameBytes], states[i]);
    EXPECT_EQ(states[i].step, 0);
  }
}

TEST(VecEnv, IsDeterministicForASeedAndEnvsDiffer) {
  auto run = [](std::uint64_t seed) {
    auto vec = VecEnv::Create(EnvKind::kDcs, testing::MakeTestEnvData(3), {}, 3, seed).value();
    std::vector<std::uint8_t> frames(3 * kFrameBytes);
    std::vector<EnvState> states(3);
    std::vector<StepResult> results(3);
    ObservationBatch out{frames.data(), nullptr, states.data()};
    vec->Reset(out);
    std::vector<int> trace;
    std::vector<Action> actions(3);
    for (int t = 0; t < 120; ++t) {  // crosses two auto-resets
      for (int i = 0; i < 3; ++i) actions[i] = Action::Discrete((t + i) % 5);
      vec->Step(actions.data(), out, {results.data(), nullptr, nullptr});
      for (const EnvState& s : states) {
        trace.push_back(s.subject);
        trace.push_back(s.tilt);
        trace.push_back(s.pan);
      }
    }
    return trace;
  };
  EXPECT_EQ(run(3), run(3));
  EXPECT_NE(run(3), run(4));
  auto vec = VecEnv::Create(EnvKind::kDcs, testing::MakeTestEnvData(3), {}, 8, 0).value();
  std::vector<std::uint8_t> frames(8 * kFrameBytes);
  std::vector<EnvState> states(8);
  vec->Reset({frames.data(), nullptr, states.data()});
  int distinct = 0;
  for (int i = 1; i < 8; ++i)
    distinct += states[i].tilt != states[0].tilt || states[i].pan != states[0].pan;
  EXPECT_GT(distinct, 3);
}

TEST(VecEnv, RejectsZeroEnvs) {
  EXPECT_FALSE(VecEnv::Create(EnvKind::kDcs, testing::MakeTestEnvData(1), {}, 0, 0).ok());
}

}  // namespace
}  // namespace camrl::env
