#include "learner/network_agents.h"

#include <gtest/gtest.h>

#include <filesystem>

#include "common/env/evaluate.h"
#include "common/env/test_env_data.h"
#include "common/nn/checkpoint/checkpoint.h"
#include "learner/learner_core.h"
#include "learner/test_support.h"

namespace camrl::learner {
namespace {

namespace fs = std::filesystem;
using testing::RandomBatch;
using testing::TempPath;
using testing::TestConfig;

// Trains a few updates so the weights (and BN statistics) differ from any fresh network.
std::unique_ptr<LearnerCore> TrainedCore(const std::string& config_text, int action_dim, int actions) {
  auto core = LearnerCore::Create(TestConfig(config_text));
  EXPECT_TRUE(core.ok()) << core.status().ToString();
  for (int i = 0; i < 3; ++i) {
    auto u = (*core)->Update(RandomBatch(8, action_dim, actions, 100 + i));
    EXPECT_TRUE(u.ok()) << u.status().ToString();
  }
  return std::move(core).value();
}

void ExpectSameFinalStates(const env::EvalResult& a, const env::EvalResult& b) {
  ASSERT_EQ(a.final_states.size(), b.final_states.size());
  for (std::size_t i = 0; i < a.final_states.size(); ++i) {
    EXPECT_EQ(a.final_states[i].tilt, b.final_states[i].tilt) << i;
    EXPECT_EQ(a.final_states[i].pan, b.final_states[i].pan) << i;
    EXPECT_EQ(a.final_states[i].cx, b.final_states[i].cx) << i;
    EXPECT_EQ(a.final_states[i].cy, b.final_states[i].cy) << i;
    EXPECT_EQ(a.final_states[i].z, b.final_states[i].z) << i;
  }
  EXPECT_DOUBLE_EQ(a.mean_error, b.mean_error);
}

TEST(NetworkAgents, DqnAgentRestoredFromCheckpointActsLikeTheLearnersNetwork) {
  auto core = TrainedCore("env { kind: \"dcs\" }", 0, 5);
  const std::string path = TempPath("dqn.ckpt");
  ASSERT_TRUE(checkpoint::SaveCheckpointFile(path, core->Snapshot()).ok());
  auto agent = LoadDqnAgent(path, env::EnvKind::kDcs);
  ASSERT_TRUE(agent.ok()) << agent.status().ToString();

  auto data = env::testing::MakeTestEnvData(2);
  env::EvalOptions o;
  o.episodes = 30;
  o.batch = 16;
  auto mine = core->Evaluate(data, o);
  auto theirs = env::Evaluate(env::EnvKind::kDcs, data, **agent, o);
  ASSERT_TRUE(mine.ok() && theirs.ok());
  ExpectSameFinalStates(*mine, *theirs);

  // The Q values themselves agree, not only the argmax.
  auto state = checkpoint::LoadCheckpointFile(path);
  ASSERT_TRUE(state.ok());
  auto net = QNetworkFromWeights(state->networks[0]);
  ASSERT_TRUE(net.ok()) << net.status().ToString();
  transport::SampleBatch b = RandomBatch(4, 0, 5, 9);
  std::vector<float> q1(4 * 5), q2(4 * 5);
  (*net)->Predict(nn::Observations::Frames(b.obs.data(), 4), q1.data());
  auto fresh = LearnerCore::Create(TestConfig("env { kind: \"dcs\" }"));
  ASSERT_TRUE(fresh.ok());
  ASSERT_TRUE((*fresh)->Restore(*state).ok());
  nn::LearnerState snap = core->Snapshot();
  auto ref = QNetworkFromWeights(snap.networks[0]);
  ASSERT_TRUE(ref.ok());
  (*ref)->Predict(nn::Observations::Frames(b.obs.data(), 4), q2.data());
  for (int i = 0; i < 20; ++i) EXPECT_FLOAT_EQ(q1[i], q2[i]);
  fs::remove(path);
}

TEST(NetworkAgents, DdpgAgentRestoredFromCheckpointActsLikeTheLearnersActor) {
  auto core = TrainedCore("env { kind: \"ccs-cont\" } learner { algorithm: \"ddpg\" }", 3, 0);
  const std::string path = TempPath("ddpg.ckpt");
  ASSERT_TRUE(checkpoint::SaveCheckpointFile(path, core->Snapshot()).ok());
  auto agent = LoadDdpgAgent(path, env::EnvKind::kCcsCont);
  ASSERT_TRUE(agent.ok()) << agent.status().ToString();
  auto data = env::testing::MakeTestEnvData(2);
  env::EvalOptions o;
  o.episodes = 6;
  o.batch = 6;
  auto mine = core->Evaluate(data, o);
  auto theirs = env::Evaluate(env::EnvKind::kCcsCont, data, **agent, o);
  ASSERT_TRUE(mine.ok() && theirs.ok());
  ExpectSameFinalStates(*mine, *theirs);
  fs::remove(path);
}

TEST(NetworkAgents, LoadRejectsWrongAlgorithmWrongKindAndMissingFile) {
  auto core = TrainedCore("env { kind: \"dcs\" }", 0, 5);
  const std::string path = TempPath("kind.ckpt");
  ASSERT_TRUE(checkpoint::SaveCheckpointFile(path, core->Snapshot()).ok());

  auto ddpg = LoadDdpgAgent(path, env::EnvKind::kCcsCont);
  ASSERT_FALSE(ddpg.ok());
  EXPECT_NE(ddpg.status().message().find("ddqn"), std::string::npos) << ddpg.status().message();

  auto ccs = LoadDqnAgent(path, env::EnvKind::kCcs);  // 5 outputs, CCS has 7 actions
  ASSERT_FALSE(ccs.ok());
  EXPECT_NE(ccs.status().message().find(path), std::string::npos);

  auto missing = LoadDqnAgent(path + ".absent", env::EnvKind::kDcs);
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.status().message().find(".absent"), std::string::npos);
  fs::remove(path);
}

TEST(NetworkAgents, QNetworkAgentRefusesAnEnvWithAnotherActionCount) {
  nn::QNetworkOptions o;
  o.outputs = 5;
  QNetworkAgent agent(std::make_unique<nn::QNetwork>(o, 3), "q");
  std::vector<std::uint8_t> frame(kFrameBytes, 100);
  env::Action action;
  env::AgentInput in{env::EnvKind::kCcs, 1, nullptr, frame.data(), nullptr};
  EXPECT_FALSE(agent.Act(in, &action).ok());
  in.kind = env::EnvKind::kDcs;
  ASSERT_TRUE(agent.Act(in, &action).ok());
  EXPECT_GE(action.discrete, 0);
  EXPECT_LT(action.discrete, 5);
}

TEST(NetworkAgents, RebuildsEveryTrunkVariantFromItsSignature) {
  for (nn::Activation act : {nn::Activation::kElu, nn::Activation::kRelu}) {
    for (nn::Regularization reg : {nn::Regularization::kNone, nn::Regularization::kDropout,
                                   nn::Regularization::kBatchNorm,
                                   nn::Regularization::kBatchNormDropout}) {
      nn::QNetworkOptions o;
      o.outputs = 7;
      o.trunk.activation = act;
      o.trunk.regularization = reg;
      nn::QNetwork net(o, 5);
      auto rebuilt = QNetworkFromWeights(nn::CaptureWeights(net, "online"));
      ASSERT_TRUE(rebuilt.ok()) << rebuilt.status().ToString();
      EXPECT_EQ((*rebuilt)->signature(), net.signature());
    }
  }
  nn::NetworkWeights bad;
  bad.signature = "q_net(outputs=x,act=elu,reg=bn,in=64x64x3)";
  EXPECT_FALSE(QNetworkFromWeights(bad).ok());
}

}  // namespace
}  // namespace camrl::learner
