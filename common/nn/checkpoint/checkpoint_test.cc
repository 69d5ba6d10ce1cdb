#include "common/nn/checkpoint/checkpoint.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <random>

#include "common/frame.h"
#include "common/nn/ddpg_learner.h"
#include "common/nn/ddqn_learner.h"

namespace camrl::checkpoint {
namespace {

std::vector<std::uint8_t> RandomFrames(int n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::vector<std::uint8_t> f(std::size_t(n) * kFrameBytes);
  for (auto& v : f) v = static_cast<std::uint8_t>(rng() & 0xff);
  return f;
}

std::string TempPath(const std::string& name) {
  const char* dir = std::getenv("TEST_TMPDIR");
  return std::string(dir ? dir : "/tmp") + "/camrl_ckpt_" + std::to_string(::getpid()) + "_" + name;
}

nn::DdqnOptions Ddqn(int actions) {
  nn::DdqnOptions o;
  o.network.outputs = actions;
  return o;
}

struct Batch {
  std::vector<std::uint8_t> s = RandomFrames(4, 1), s2 = RandomFrames(4, 2);
  std::vector<std::int32_t> a = {0, 1, 2, 3};
  std::vector<float> r = {1, 0, 0.5f, 0.2f}, d = {0.95f, 0.95f, 0.f, 0.95f};
  nn::DdqnBatch get() { return {s.data(), a.data(), r.data(), s2.data(), d.data(), 4}; }
};

TEST(WeightsTest, RoundTripGivesIdenticalOutputs) {
  nn::DdqnLearner learner(Ddqn(7));
  Batch b;
  learner.Update(b.get());  // BN running stats no longer at their initial values
  const std::string bytes = SerializeWeights(learner.online(), 12, 34);
  nn::QNetwork actor_net(Ddqn(7).network, 999);
  WeightsInfo info;
  ASSERT_TRUE(LoadWeights(bytes, &actor_net, &info).ok());
  EXPECT_EQ(info.version, 12);
  EXPECT_EQ(info.learner_step, 34);
  EXPECT_EQ(info.signature_hash, actor_net.signature_hash());
  std::vector<float> q1(4 * 7), q2(4 * 7);
  learner.QValues(nn::Observations::Frames(b.s.data(), 4), q1.data());
  actor_net.Predict(nn::Observations::Frames(b.s.data(), 4), q2.data());
  EXPECT_EQ(q1, q2);
  auto peek = PeekWeights(bytes);
  ASSERT_TRUE(peek.ok());
  EXPECT_EQ(peek->signature, actor_net.signature());
}

TEST(WeightsTest, MismatchedArchitectureIsRejectedNamingBoth) {
  nn::QNetwork five(Ddqn(5).network, 1), seven(Ddqn(7).network, 1);
  const auto before = seven.params().values();
  Status s = LoadWeights(SerializeWeights(five, 1, 1), &seven);
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.message(),
            "weights: architecture mismatch: file has q_net(outputs=5,act=elu,reg=bn,in=64x64x3) "
            "but this process builds q_net(outputs=7,act=elu,reg=bn,in=64x64x3)");
  EXPECT_EQ(seven.params().values(), before);
}

TEST(WeightsTest, CorruptOrTruncatedBytesAreDataLoss) {
  nn::QNetwork net(Ddqn(7).network, 1);
  const std::string bytes = SerializeWeights(net, 1, 1);
  const auto before = net.params().values();
  for (std::size_t cut : {std::size_t{0}, std::size_t{10}, bytes.size() / 2, bytes.size() - 1}) {
    Status s = LoadWeights(std::string_view(bytes).substr(0, cut), &net);
    EXPECT_FALSE(s.ok()) << cut;
    EXPECT_EQ(s.code(), StatusCode::kDataLoss) << s.ToString();
  }
  std::string flipped = bytes;
  flipped[bytes.size() / 2] ^= 0x40;  // inside the float payload
  Status s = LoadWeights(flipped, &net);
  EXPECT_EQ(s.code(), StatusCode::kDataLoss) << s.ToString();
  EXPECT_EQ(net.params().values(), before);
  EXPECT_FALSE(LoadWeights("definitely not a protobuf", &net).ok());
}

TEST(CheckpointFileTest, DdqnSaveLoadContinuesIdentically) {
  nn::DdqnLearner a(Ddqn(7));
  Batch b;
  a.Update(b.get());
  nn::LearnerState st = a.Snapshot();
  st.env_steps = 777;
  st.extra["epsilon"] = "0.5";
  const std::string path = TempPath("ddqn.pb");
  ASSERT_TRUE(SaveCheckpointFile(path, st).ok());
  nn::DdqnOptions other = Ddqn(7);
  other.seed = 5;
  nn::DdqnLearner c(other);
  nn::LearnerState loaded;
  Status s = RestoreLearnerFromFile(path, &c, &loaded);
  ASSERT_TRUE(s.ok()) << s.ToString();
  EXPECT_EQ(loaded.env_steps, 777);
  EXPECT_EQ(loaded.extra.at("epsilon"), "0.5");
  EXPECT_EQ(c.step(), 1);
  a.Update(b.get());
  c.Update(b.get());
  EXPECT_EQ(a.online().params().values(), c.online().params().values());
  EXPECT_EQ(a.target().buffers().values(), c.target().buffers().values());
  std::remove(path.c_str());
}

TEST(CheckpointFileTest, DdpgRoundTrip) {
  nn::DdpgLearner a{nn::DdpgOptions{}};
  const std::string path = TempPath("ddpg.pb");
  ASSERT_TRUE(SaveCheckpointFile(path, a.Snapshot()).ok());
  nn::DdpgOptions o;
  o.seed = 3;
  nn::DdpgLearner b(o);
  ASSERT_TRUE(RestoreLearnerFromFile(path, &b).ok());
  EXPECT_EQ(a.online().params().values(), b.online().params().values());
  std::remove(path.c_str());
}

TEST(CheckpointFileTest, TruncatedCorruptMismatchedAndMissingFilesAreClearErrors) {
  nn::DdqnLearner five(Ddqn(5));
  const std::string path = TempPath("bad.pb");
  ASSERT_TRUE(SaveCheckpointFile(path, five.Snapshot()).ok());
  std::string bytes;
  {
    std::ifstream in(path, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), {});
  }
  nn::DdqnLearner seven(Ddqn(7));
  Status s = RestoreLearnerFromFile(path, &seven);
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.message(), "checkpoint " + path +
                             ": online: architecture mismatch: file has "
                             "q_net(outputs=5,act=elu,reg=bn,in=64x64x3) but this process "
                             "builds q_net(outputs=7,act=elu,reg=bn,in=64x64x3)");
  {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(bytes.data(), std::streamsize(bytes.size() * 2 / 3));
  }
  s = RestoreLearnerFromFile(path, &five);
  EXPECT_EQ(s.code(), StatusCode::kDataLoss) << s.ToString();
  EXPECT_NE(s.message().find(path), std::string::npos);
  {
    std::string corrupt = bytes;
    corrupt[corrupt.size() / 3] ^= 0x01;
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(corrupt.data(), std::streamsize(corrupt.size()));
  }
  s = RestoreLearnerFromFile(path, &five);
  EXPECT_EQ(s.code(), StatusCode::kDataLoss) << s.ToString();
  std::remove(path.c_str());
  s = RestoreLearnerFromFile(path, &five);
  EXPECT_EQ(s.code(), StatusCode::kNotFound) << s.ToString();
  // A weights payload is not a checkpoint.
  {
    const std::string w = SerializeWeights(five.online(), 1, 1);
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(w.data(), std::streamsize(w.size()));
  }
  s = RestoreLearnerFromFile(path, &five);
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find("camrl.WeightsProto"), std::string::npos) << s.message();
  std::remove(path.c_str());
}

TEST(CheckpointFileTest, SaveIntoMissingDirectoryFails) {
  nn::DdqnLearner l(Ddqn(5));
  Status s = SaveCheckpointFile("/nonexistent-dir/x/ckpt.pb", l.Snapshot());
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find("/nonexistent-dir/x/ckpt.pb"), std::string::npos);
}

}  // namespace
}  // namespace camrl::checkpoint
