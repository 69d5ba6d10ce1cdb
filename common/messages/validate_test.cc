#include "common/messages/validate.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace camrl::transport {
namespace {

TrajectoryChunk GoodChunk(int n = 10) {
  TrajectoryChunk c;
  c.frames.assign((n + 1) * kFrameBytes, 7);
  c.actions.assign(n, 4);
  c.rewards.assign(n, 0.5f);
  c.errors.assign(n, 0.1f);
  c.terminals.assign(n, 0);
  return c;
}

ChunkRejectReason ReasonOf(const TrajectoryChunk& c, const ChunkLimits& limits = {}) {
  ChunkRejectReason r = ChunkRejectReason::kCount;
  Status s = ValidateChunk(c, limits, &r);
  EXPECT_EQ(s.ok(), r == ChunkRejectReason::kNone) << s.ToString();
  return r;
}

TEST(ValidateTest, AcceptsWellFormedChunks) {
  EXPECT_EQ(ReasonOf(GoodChunk()), ChunkRejectReason::kNone);
  EXPECT_EQ(ReasonOf(GoodChunk(1)), ChunkRejectReason::kNone);
  ChunkLimits cont;
  cont.num_actions = 0;
  auto c = GoodChunk(3);
  c.actions.clear();
  c.action_dim = 3;
  c.continuous_actions = {-1.f, 0.f, 1.f, 0.5f, -0.5f, 0.f, 0.f, 0.f, 0.f};
  EXPECT_EQ(ReasonOf(c, cont), ChunkRejectReason::kNone);
}

TEST(ValidateTest, RejectsWrongFrameSize) {
  auto c = GoodChunk();
  c.frames.resize(c.frames.size() - 12288);  // K frames instead of K + 1
  EXPECT_EQ(ReasonOf(c), ChunkRejectReason::kFrameSize);
  Status s = ValidateChunk(c, {});
  EXPECT_NE(s.message().find("frames"), std::string::npos) << s.message();
}

TEST(ValidateTest, RejectsNonFiniteRewardsAndErrors) {
  auto c = GoodChunk();
  c.rewards[3] = std::numeric_limits<float>::quiet_NaN();
  EXPECT_EQ(ReasonOf(c), ChunkRejectReason::kNonFinite);
  c = GoodChunk();
  c.rewards[0] = 1e9f;
  EXPECT_EQ(ReasonOf(c), ChunkRejectReason::kNonFinite);
  c = GoodChunk();
  c.errors[9] = std::numeric_limits<float>::infinity();
  EXPECT_EQ(ReasonOf(c), ChunkRejectReason::kNonFinite);
}

TEST(ValidateTest, RejectsOutOfRangeActions) {
  auto c = GoodChunk();
  c.actions[2] = 5;  // DCS has 0..4
  EXPECT_EQ(ReasonOf(c), ChunkRejectReason::kActionRange);
  c.actions[2] = -1;
  EXPECT_EQ(ReasonOf(c), ChunkRejectReason::kActionRange);
  ChunkLimits cont;
  cont.num_actions = 0;
  c = GoodChunk(1);
  c.actions.clear();
  c.action_dim = 3;
  c.continuous_actions = {0.f, 1.5f, 0.f};
  EXPECT_EQ(ReasonOf(c, cont), ChunkRejectReason::kActionRange);
  c.continuous_actions = {0.f, std::nanf(""), 0.f};
  EXPECT_EQ(ReasonOf(c, cont), ChunkRejectReason::kActionRange);
  // actor.clip_noisy_action false: the replay accepts keras-rl's unclipped noisy actions up
  // to the wider bound, and still names the bound when a value is beyond it.
  cont.max_abs_action = 2.f;
  c.continuous_actions = {0.f, 1.5f, -2.f};
  EXPECT_EQ(ReasonOf(c, cont), ChunkRejectReason::kNone);
  c.continuous_actions = {0.f, 2.5f, 0.f};
  Status s = ValidateChunk(c, cont, nullptr);
  EXPECT_NE(s.message().find("continuous_actions[1] = 2.500000, expected [-2, 2]"), std::string::npos)
      << s.message();
}

TEST(ValidateTest, RejectsWrongActionKindAndSizes) {
  auto c = GoodChunk();
  c.action_dim = 3;
  EXPECT_EQ(ReasonOf(c), ChunkRejectReason::kActionKind);
  c = GoodChunk();
  c.terminals.pop_back();
  EXPECT_EQ(ReasonOf(c), ChunkRejectReason::kFieldSize);
  c = GoodChunk();
  c.actions.push_back(0);
  EXPECT_EQ(ReasonOf(c), ChunkRejectReason::kFieldSize);
  EXPECT_EQ(ReasonOf(GoodChunk(65)), ChunkRejectReason::kStepCount);
  TrajectoryChunk empty;
  EXPECT_EQ(ReasonOf(empty), ChunkRejectReason::kStepCount);
}

TEST(ValidateTest, WeightsNeedMatchingChecksumAndArchitecture) {
  Weights w;
  w.version = 3;
  w.architecture_hash = 42;
  w.payload = {1, 2, 3, 4};
  w.checksum = PayloadChecksum(w.payload.data(), w.payload.size());
  EXPECT_TRUE(ValidateWeights(w, 42).ok());
  EXPECT_TRUE(ValidateWeights(w, 0).ok());
  Status s = ValidateWeights(w, 43);
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find("architecture"), std::string::npos);
  w.payload[0] ^= 1;
  EXPECT_NE(ValidateWeights(w, 42).message().find("checksum"), std::string::npos);
  w.payload.clear();
  EXPECT_FALSE(ValidateWeights(w, 0).ok());
}

TEST(ValidateTest, Fnv1a64MatchesReferenceVectors) {
  EXPECT_EQ(Fnv1a64(nullptr, 0), 0xcbf29ce484222325ull);
  const std::uint8_t a[] = {'a'};
  EXPECT_EQ(Fnv1a64(a, 1), 0xaf63dc4c8601ec8cull);
}

TEST(ValidateTest, PayloadChecksumSeesEveryByteAndTheLength) {
  std::vector<std::uint8_t> p(1000003);
  for (std::size_t i = 0; i < p.size(); ++i) p[i] = static_cast<std::uint8_t>(i * 13);
  const std::uint64_t h = PayloadChecksum(p.data(), p.size());
  for (std::size_t at : {std::size_t{0}, std::size_t{31}, std::size_t{500000}, p.size() - 1}) {
    p[at] ^= 0x10;
    EXPECT_NE(PayloadChecksum(p.data(), p.size()), h) << at;
    p[at] ^= 0x10;
  }
  EXPECT_EQ(PayloadChecksum(p.data(), p.size()), h);
  EXPECT_NE(PayloadChecksum(p.data(), p.size() - 1), h);
}

TEST(ValidateTest, SampleBatchSizesAreChecked) {
  SampleBatch b;
  b.Resize(4, 0);
  EXPECT_TRUE(ValidateSampleBatch(b, 0).ok());
  EXPECT_FALSE(ValidateSampleBatch(b, 3).ok());
  b.next_obs.pop_back();
  EXPECT_FALSE(ValidateSampleBatch(b).ok());
  b.Resize(4, 0);
  b.rewards[1] = std::nanf("");
  EXPECT_FALSE(ValidateSampleBatch(b).ok());
  b.Resize(4, 3);
  b.rewards[1] = 0.f;
  EXPECT_TRUE(ValidateSampleBatch(b, 3).ok());
  b.continuous_actions[7] = std::numeric_limits<float>::infinity();
  Status s = ValidateSampleBatch(b, 3);
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find("continuous_actions[7]"), std::string::npos) << s.ToString();
  SampleRequest r{1, 2, 0};
  EXPECT_FALSE(ValidateSampleRequest(r, 64).ok());
  r.batch_size = 65;
  EXPECT_FALSE(ValidateSampleRequest(r, 64).ok());
  r.batch_size = 32;
  EXPECT_TRUE(ValidateSampleRequest(r, 64).ok());
}

TEST(ValidateTest, StatsMustBeFinite) {
  RoleStats s;
  s.role = "actor";
  s.values = {{"steps", 3}};
  EXPECT_TRUE(ValidateRoleStats(s).ok());
  s.values.push_back({"loss", std::nan("")});
  EXPECT_FALSE(ValidateRoleStats(s).ok());
  s.role.clear();
  EXPECT_FALSE(ValidateRoleStats(s).ok());
}

TEST(ValidateTest, ControlIsAKnownCommandWithABoundedReason) {
  ControlMessage c;
  c.reason = "learner finished";
  EXPECT_TRUE(ValidateControl(c).ok());
  c.command = static_cast<ControlCommand>(7);
  Status s = ValidateControl(c);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("command 7"), std::string::npos) << s.message();
  c.command = ControlCommand::kStop;
  c.reason.assign(kMaxControlReasonBytes + 1, 'x');
  EXPECT_NE(ValidateControl(c).message().find("reason"), std::string::npos);
}

}  // namespace
}  // namespace camrl::transport
