#include "actor/chunk_builder.h"

#include <gtest/gtest.h>

#include <vector>

#include "common/messages/validate.h"

namespace camrl::actor {
namespace {

std::vector<std::uint8_t> Frame(std::uint8_t v) { return std::vector<std::uint8_t>(kFrameBytes, v); }

ChunkStep Step(int a, bool end, std::uint64_t version = 1) {
  ChunkStep s;
  s.discrete_action = a;
  s.reward = 0.5f;
  s.error = 0.1f;
  s.episode_end = end;
  s.policy_version = version;
  return s;
}

TEST(ChunkBuilder, CutsAnEpisodeIntoChunksOfKStepsWithKPlus1Frames) {
  ChunkBuilder b(3, 10, 0);
  auto f0 = Frame(0);
  b.BeginEpisode(7, f0.data());
  transport::TrajectoryChunk c;
  std::vector<transport::TrajectoryChunk> chunks;
  for (int t = 0; t < 50; ++t) {
    auto next = Frame(static_cast<std::uint8_t>(t + 1));
    b.AddStep(Step(t % 5, t == 49), next.data());
    if (b.ready()) {
      b.TakeChunk(&c);
      chunks.push_back(c);
    }
  }
  ASSERT_EQ(chunks.size(), 5u);
  for (int k = 0; k < 5; ++k) {
    const auto& ch = chunks[k];
    EXPECT_EQ(ch.num_steps(), 10);
    EXPECT_EQ(ch.frames.size(), 11 * kFrameBytes);
    EXPECT_EQ(ch.env_index, 3u);
    EXPECT_EQ(ch.episode_id, 7u);
    EXPECT_EQ(ch.first_step, static_cast<std::uint32_t>(10 * k));
    // Frame i of chunk k is the observation before step 10k + i.
    for (int i = 0; i <= 10; ++i) EXPECT_EQ(ch.frame(i)[0], 10 * k + i);
    EXPECT_EQ(ch.episode_end, k == 4);
    transport::ChunkLimits limits;
    EXPECT_TRUE(transport::ValidateChunk(ch, limits).ok());
  }
}

TEST(ChunkBuilder, MarksOnlyTheTimeLimitStepTerminal) {
  ChunkBuilder b(0, 4, 0);
  auto f = Frame(1);
  b.BeginEpisode(0, f.data());
  transport::TrajectoryChunk c;
  int terminals = 0, steps = 0;
  for (int t = 0; t < 6; ++t) {
    b.AddStep(Step(0, t == 5), f.data());
    if (b.ready()) {
      b.TakeChunk(&c);
      for (auto v : c.terminals) terminals += v;
      steps += c.num_steps();
      if (c.episode_end) {
        EXPECT_EQ(c.terminals.back(), 1);
      }
    }
  }
  EXPECT_EQ(steps, 6);  // a chunk of 4 then a short one of 2 at the episode end
  EXPECT_EQ(terminals, 1);
  EXPECT_EQ(c.num_steps(), 2);
}

TEST(ChunkBuilder, CreditsAChunkToTheVersionOfItsFirstAction) {
  ChunkBuilder b(0, 3, 0);
  auto f = Frame(2);
  b.BeginEpisode(0, f.data());
  b.AddStep(Step(1, false, 4), f.data());
  b.AddStep(Step(1, false, 5), f.data());
  b.AddStep(Step(1, false, 6), f.data());
  ASSERT_TRUE(b.ready());
  transport::TrajectoryChunk c;
  b.TakeChunk(&c);
  EXPECT_EQ(c.policy_version, 4u);
}

TEST(ChunkBuilder, StoresContinuousActions) {
  ChunkBuilder b(0, 2, 3);
  auto f = Frame(9);
  b.BeginEpisode(0, f.data());
  float a0[3] = {0.1f, -0.2f, 1.0f}, a1[3] = {-1.f, 0.f, 0.5f};
  ChunkStep s = Step(0, false);
  s.continuous_action = a0;
  b.AddStep(s, f.data());
  s.continuous_action = a1;
  b.AddStep(s, f.data());
  transport::TrajectoryChunk c;
  b.TakeChunk(&c);
  ASSERT_EQ(c.continuous_actions.size(), 6u);
  EXPECT_FLOAT_EQ(c.continuous_actions[2], 1.0f);
  EXPECT_FLOAT_EQ(c.continuous_actions[3], -1.0f);
  EXPECT_EQ(c.action_dim, 3u);
  EXPECT_TRUE(c.actions.empty());
  transport::ChunkLimits limits;
  limits.num_actions = 0;
  EXPECT_TRUE(transport::ValidateChunk(c, limits).ok());
}

}  // namespace
}  // namespace camrl::actor
