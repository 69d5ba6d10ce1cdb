#include "actor/policy.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "common/nn/checkpoint/checkpoint.h"

namespace camrl::actor {
namespace {

std::vector<std::uint8_t> Frames(int n) {
  std::vector<std::uint8_t> f(std::size_t(n) * kFrameBytes);
  for (std::size_t i = 0; i < f.size(); ++i) f[i] = static_cast<std::uint8_t>((i * 37) % 251);
  return f;
}

transport::Weights WeightsOf(const nn::Network& net, std::uint64_t version) {
  transport::Weights w;
  w.version = version;
  w.architecture_hash = net.signature_hash();
  std::string bytes = checkpoint::SerializeWeights(net, static_cast<std::int64_t>(version), 0);
  w.payload.assign(bytes.begin(), bytes.end());
  return w;
}

TEST(ActorPolicy, ActsGreedilyLikeTheLearnersNetworkOnceLoaded) {
  nn::TrunkOptions trunk;
  nn::QNetworkOptions qo;
  qo.outputs = 5;
  qo.trunk = trunk;
  nn::QNetwork learner_net(qo, 42);
  auto policy = ActorPolicy::Create(env::EnvKind::kDcs, trunk, 1);
  ASSERT_TRUE(policy.ok());
  EXPECT_EQ((*policy)->architecture_hash(), learner_net.signature_hash());
  EXPECT_FALSE((*policy)->has_weights());
  ASSERT_TRUE((*policy)->Load(WeightsOf(learner_net, 3)).ok());
  EXPECT_EQ((*policy)->version(), 3u);

  const int n = 6;
  auto frames = Frames(n);
  std::vector<float> q(n * 5);
  learner_net.Predict(nn::Observations::Frames(frames.data(), n), q.data());
  std::vector<env::Action> actions(n);
  (*policy)->Act(frames.data(), n, 0.0, actions.data());
  for (int i = 0; i < n; ++i) {
    const float* qi = q.data() + i * 5;
    EXPECT_EQ(actions[i].discrete, std::max_element(qi, qi + 5) - qi);
  }
}

TEST(ActorPolicy, RejectsWeightsOfAnotherArchitectureAndKeepsItsOwn) {
  nn::TrunkOptions trunk;
  nn::QNetworkOptions qo;
  qo.outputs = 7;  // CCS network offered to a DCS actor
  nn::QNetwork other(qo, 1);
  auto policy = ActorPolicy::Create(env::EnvKind::kDcs, trunk, 1);
  ASSERT_TRUE(policy.ok());
  EXPECT_FALSE((*policy)->Load(WeightsOf(other, 2)).ok());
  EXPECT_FALSE((*policy)->has_weights());
}

TEST(ActorPolicy, ExploresUniformlyAtEpsilonOne) {
  auto policy = ActorPolicy::Create(env::EnvKind::kDcs, nn::TrunkOptions(), 5);
  ASSERT_TRUE(policy.ok());
  const int n = 2000;
  std::vector<std::uint8_t> frames(std::size_t(n) * kFrameBytes, 100);
  std::vector<env::Action> actions(n);
  (*policy)->Act(frames.data(), n, 1.0, actions.data());  // no weights: random anyway
  std::vector<int> counts(5, 0);
  for (const auto& a : actions) {
    ASSERT_GE(a.discrete, 0);
    ASSERT_LT(a.discrete, 5);
    ++counts[a.discrete];
  }
  for (int c : counts) EXPECT_NEAR(c, n / 5, 100);
}

// 50 actions of a loaded continuous policy with Gaussian noise `sigma` and the given bound.
std::vector<env::Action> NoisyContinuousActions(float bound, double sigma) {
  nn::TrunkOptions trunk;
  nn::ActorCriticOptions ao;
  ao.trunk = trunk;
  nn::ActorCritic net(ao, 3);
  auto policy = ActorPolicy::Create(env::EnvKind::kCcsCont, trunk, 2);
  EXPECT_TRUE(policy.ok());
  if (!policy.ok()) return {};
  EXPECT_TRUE((*policy)->Load(WeightsOf(net, 1)).ok());
  (*policy)->set_noisy_action_bound(bound);
  const int n = 50;
  auto frames = Frames(n);
  std::vector<env::Action> actions(n);
  (*policy)->Act(frames.data(), n, sigma, actions.data());
  return actions;
}

TEST(ActorPolicy, ContinuousNoiseStaysInsideTheActionBox) {
  const auto actions = NoisyContinuousActions(1.f, 5.0);  // huge sigma: clipping must hold
  ASSERT_EQ(actions.size(), 50u);
  int at_bound = 0;
  for (const auto& a : actions) {
    for (float v : a.continuous) {
      EXPECT_GE(v, -1.f);
      EXPECT_LE(v, 1.f);
      at_bound += (v == 1.f || v == -1.f);
    }
  }
  EXPECT_GT(at_bound, 0);
}

// actor.clip_noisy_action false: the noise may carry a component past the tanh range, up to
// the env's wider bound and no further.
TEST(ActorPolicy, UnclippedNoiseLeavesTheUnitBoxButStaysInsideTheWiderBound) {
  const auto actions = NoisyContinuousActions(env::kMaxUnclippedAction, 0.8);
  ASSERT_EQ(actions.size(), 50u);
  int beyond_one = 0, at_bound = 0;
  for (const auto& a : actions) {
    for (float v : a.continuous) {
      EXPECT_GE(v, -env::kMaxUnclippedAction);
      EXPECT_LE(v, env::kMaxUnclippedAction);
      beyond_one += std::abs(v) > 1.f;
      at_bound += std::abs(v) == env::kMaxUnclippedAction;
    }
  }
  EXPECT_GT(beyond_one, 10);
  EXPECT_GT(at_bound, 0);
}

}  // namespace
}  // namespace camrl::actor
