#include "learner/learner_core.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>

#include "common/data/synth.h"
#include "common/env/test_env_data.h"
#include "common/nn/checkpoint/checkpoint.h"
#include "learner/network_agents.h"
#include "learner/splits.h"
#include "learner/test_support.h"

namespace camrl::learner {
namespace {

using testing::RandomBatch;
using testing::TempPath;
using testing::TestConfig;

TEST(TerminalsToDiscounts, TerminalHasNoBootstrapOthersGetGamma) {
  std::vector<float> d;
  TerminalsToDiscounts({0, 1, 0, 1}, 0.95f, &d);
  ASSERT_EQ(d.size(), 4u);
  EXPECT_FLOAT_EQ(d[0], 0.95f);
  EXPECT_FLOAT_EQ(d[1], 0.f);
  EXPECT_FLOAT_EQ(d[2], 0.95f);
  EXPECT_FLOAT_EQ(d[3], 0.f);
}

TEST(LearnerOptions, DdqnTakesTheConfigsHyperParameters) {
  ExperimentConfig c = TestConfig(
      "env { kind: \"ccs\" } learner { lr: 0.0005 tau: 0.01 huber_delta: 2 activation: \"relu\" "
      "regularisation: \"dropout\" dropout: 0.3 optimizer: \"adam\" grad_clip: 5 seed: 9 }");
  auto o = DdqnOptionsFromConfig(c);
  ASSERT_TRUE(o.ok()) << o.status().ToString();
  EXPECT_EQ(o->network.outputs, 7);
  EXPECT_EQ(o->network.trunk.activation, nn::Activation::kRelu);
  EXPECT_EQ(o->network.trunk.regularization, nn::Regularization::kDropout);
  EXPECT_FLOAT_EQ(o->network.trunk.dropout_rate, 0.3f);
  EXPECT_EQ(o->optimizer.kind, nn::OptimizerKind::kAdam);
  EXPECT_FLOAT_EQ(o->optimizer.learning_rate, 0.0005f);
  EXPECT_FLOAT_EQ(o->optimizer.clip_norm, 5.f);
  EXPECT_FLOAT_EQ(o->tau, 0.01f);
  EXPECT_FLOAT_EQ(o->huber_delta, 2.f);
  EXPECT_EQ(o->seed, 9u);
}

TEST(LearnerOptions, DdpgHasTwoLearningRates) {
  ExperimentConfig c = TestConfig(
      "env { kind: \"ccs-cont\" } learner { algorithm: \"ddpg\" lr: 0.0001 critic_lr: 0.01 }");
  auto o = DdpgOptionsFromConfig(c);
  ASSERT_TRUE(o.ok()) << o.status().ToString();
  EXPECT_EQ(o->network.action_dims, 3);
  EXPECT_FLOAT_EQ(o->actor_optimizer.learning_rate, 1e-4f);
  EXPECT_FLOAT_EQ(o->critic_optimizer.learning_rate, 1e-2f);
  EXPECT_FALSE(DdqnOptionsFromConfig(c).ok());  // no discrete actions in ccs-cont
}

TEST(LearnerOptions, EvaluationEnvTakesTheConfigsDynamics) {
  auto plain = EnvOptionsFromConfig(TestConfig("env { kind: \"ccs-cont\" } learner { algorithm: \"ddpg\" }"));
  ASSERT_TRUE(plain.ok()) << plain.status().ToString();
  EXPECT_FALSE(plain->round_to_nearest);
  auto nearest = EnvOptionsFromConfig(TestConfig(
      "env { kind: \"ccs-cont\" continuous_rounding: \"nearest\" } learner { algorithm: \"ddpg\" }"));
  ASSERT_TRUE(nearest.ok()) << nearest.status().ToString();
  EXPECT_TRUE(nearest->round_to_nearest);
}

// The actors train on env.randomise's frames; the learner evaluates on the paper's.
TEST(LearnerOptions, EvaluationEnvLeavesOutTheRandomisation) {
  const ExperimentConfig c = TestConfig(
      "env { kind: \"ccs\" a_p: 0.6 randomise { background_prob: 0.5 face_width_min: 30 face_width_max: 90 "
      "shake_px: 2 } }");
  auto training = EnvOptionsFromConfig(c);
  ASSERT_TRUE(training.ok()) << training.status().ToString();
  EXPECT_TRUE(training->scenery.Any());
  EXPECT_FLOAT_EQ(training->scenery.face_width_max, 90.f);
  EXPECT_EQ(training->scenery.shake_px, 2);
  auto evaluation = EvaluationEnvOptionsFromConfig(c);
  ASSERT_TRUE(evaluation.ok()) << evaluation.status().ToString();
  EXPECT_FALSE(evaluation->scenery.Any());
  EXPECT_FLOAT_EQ(evaluation->reward.a_p, 0.6f);
}

// env.face_centre reaches the evaluation data the learner selects models on: "code" gives
// every CCS face centre as a whole pixel, "box" the fractional scaled box centre.
TEST(LearnerSplits, ValidationPersonsAreLoadedApartAndEachMustBeThere) {
  const std::string dir = TempPath("splits_val");
  data::SynthOptions synth;
  synth.persons = 3;
  ASSERT_TRUE(data::WriteSyntheticHpid(dir, synth).ok());
  auto splits_with = [&](const std::string& val) {
    StatusOr<ExperimentConfig> c = config::ParseConfig(
        "data { dir: \"" + dir + "\" train_persons: [1, 3] val_persons: [" + val + "] test_persons: 4 }",
        "test.pbtxt");
    EXPECT_TRUE(c.ok()) << c.status().ToString();
    return LoadSplits(c.ok() ? *c : ExperimentConfig(), dir);
  };
  auto ok = splits_with("2");
  auto missing = splits_with("2, 5");
  std::filesystem::remove_all(dir);
  ASSERT_TRUE(ok.ok()) << ok.status().ToString();
  ASSERT_NE(ok->val, nullptr);
  EXPECT_EQ(ok->val_persons, "02");
  EXPECT_EQ(ok->val->persons, (std::vector<int>{2}));
  EXPECT_EQ(ok->train->persons, (std::vector<int>{1, 3}));
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.status().message().find("validation split (persons 02,05): persons 05 not found"),
            std::string::npos)
      << missing.status().message();
}

TEST(LearnerSplits, FaceCentreOfTheConfigReachesTheEvaluationData) {
  const std::string dir = TempPath("splits_synth");
  data::SynthOptions synth;
  synth.persons = 2;
  ASSERT_TRUE(data::WriteSyntheticHpid(dir, synth).ok());
  auto splits_with = [&](const std::string& centre) {
    StatusOr<ExperimentConfig> c = config::ParseConfig(
        "data { dir: \"" + dir + "\" train_persons: 1 train_persons: 2 test_persons: 3 } "
        "env { kind: \"ccs\" face_centre: \"" + centre + "\" }", "test.pbtxt");
    EXPECT_TRUE(c.ok()) << c.status().ToString();
    return LoadSplits(c.ok() ? *c : ExperimentConfig(), dir);
  };
  auto code = splits_with("code");
  auto box = splits_with("box");
  std::filesystem::remove_all(dir);
  ASSERT_TRUE(code.ok()) << code.status().ToString();
  ASSERT_TRUE(box.ok()) << box.status().ToString();
  ASSERT_EQ(code->train->subjects.size(), 4u);  // persons 1 and 2, two series each
  ASSERT_EQ(code->train->subjects[0].ccs.size(), static_cast<std::size_t>(env::kCcsNumPoses));
  int fractional_box = 0;
  for (std::size_t s = 0; s < code->train->subjects.size(); ++s) {
    for (std::size_t k = 0; k < code->train->subjects[s].ccs.size(); ++k) {
      const env::CcsImage& c = code->train->subjects[s].ccs[k];
      const env::CcsImage& b = box->train->subjects[s].ccs[k];
      EXPECT_EQ(c.face_cx, std::floor(c.face_cx));
      EXPECT_EQ(c.face_cy, std::floor(c.face_cy));
      EXPECT_LE(std::abs(c.face_cx - b.face_cx) + std::abs(c.face_cy - b.face_cy), 2.5f);
      if (b.face_cx != std::floor(b.face_cx) || b.face_cy != std::floor(b.face_cy)) ++fractional_box;
    }
  }
  EXPECT_GT(fractional_box, 0);
}

TEST(LearnerCore, UpdateCountsStepsAndReportsFiniteLoss) {
  auto core = LearnerCore::Create(TestConfig("env { kind: \"dcs\" }"));
  ASSERT_TRUE(core.ok()) << core.status().ToString();
  EXPECT_EQ((*core)->step(), 0);
  auto u = (*core)->Update(RandomBatch(8, 0, 5, 1));
  ASSERT_TRUE(u.ok()) << u.status().ToString();
  EXPECT_TRUE(std::isfinite(u->loss));
  EXPECT_TRUE(std::isfinite(u->mean_q));
  EXPECT_EQ((*core)->step(), 1);
}

TEST(LearnerCore, UpdateRejectsBatchesThatDoNotFitAndStaysUnchanged) {
  auto core = LearnerCore::Create(TestConfig("env { kind: \"dcs\" }"));
  ASSERT_TRUE(core.ok());
  transport::SampleBatch b = RandomBatch(4, 0, 5, 2);
  b.actions[2] = 5;  // DCS has actions 0..4
  EXPECT_FALSE((*core)->Update(b).ok());
  b = RandomBatch(4, 0, 5, 2);
  b.rewards.pop_back();
  EXPECT_FALSE((*core)->Update(b).ok());
  b = RandomBatch(4, 3, 0, 2);  // continuous batch for a discrete learner
  EXPECT_FALSE((*core)->Update(b).ok());
  b = RandomBatch(4, 0, 5, 2);
  b.rewards[0] = std::nanf("");
  EXPECT_FALSE((*core)->Update(b).ok());
  EXPECT_EQ((*core)->step(), 0);
  // A non-finite action would make every DDPG weight NaN.
  auto ddpg = LearnerCore::Create(TestConfig("env { kind: \"ccs-cont\" } learner { algorithm: \"ddpg\" }"));
  ASSERT_TRUE(ddpg.ok()) << ddpg.status().ToString();
  b = RandomBatch(4, 3, 0, 2);
  b.continuous_actions[5] = std::nanf("");
  auto u = (*ddpg)->Update(b);
  EXPECT_FALSE(u.ok());
  EXPECT_NE(u.status().message().find("non-finite continuous action"), std::string::npos);
  EXPECT_EQ((*ddpg)->step(), 0);
  b.continuous_actions[5] = 0.25f;
  EXPECT_TRUE((*ddpg)->Update(b).ok());
}

TEST(LearnerCore, SnapshotRestoreRoundTripsStepAndWeights) {
  auto a = LearnerCore::Create(TestConfig("env { kind: \"dcs\" }"));
  auto b = LearnerCore::Create(TestConfig("env { kind: \"dcs\" } learner { seed: 77 }"));
  ASSERT_TRUE(a.ok() && b.ok());
  ASSERT_TRUE((*a)->Update(RandomBatch(8, 0, 5, 3)).ok());
  ASSERT_TRUE((*b)->Restore((*a)->Snapshot()).ok());
  EXPECT_EQ((*b)->step(), 1);
  EXPECT_EQ((*a)->SerializeOnlineWeights(1), (*b)->SerializeOnlineWeights(1));
  // Another architecture does not restore.
  auto c = LearnerCore::Create(TestConfig("env { kind: \"ccs\" }"));
  ASSERT_TRUE(c.ok());
  EXPECT_FALSE((*c)->Restore((*a)->Snapshot()).ok());
}

// The faithful configuration must train bit-for-bit as it did before the improvements
// beyond the paper (learner.dueling, learner.augment) existed: the checksums below were
// computed with the code of commit a6b7d67, before those options were added. A change here
// means the default path changed, which would silently alter the paper's rows.
// One thread: the checksums are of the single-threaded engine's arithmetic.
std::uint64_t OnlineWeightsAfterUpdates(const std::string& config_text, int action_dim,
                                        int num_actions, int updates) {
  ExperimentConfig config = TestConfig(config_text);
  config.mutable_learner()->set_threads(1);
  auto core = LearnerCore::Create(config);
  EXPECT_TRUE(core.ok()) << core.status().ToString();
  if (!core.ok()) return 0;
  for (int k = 0; k < updates; ++k) {
    auto u = (*core)->Update(RandomBatch(32, action_dim, num_actions, 1000 + k));
    EXPECT_TRUE(u.ok()) << u.status().ToString();
  }
  const std::string w = (*core)->SerializeOnlineWeights(1);
  return nn::Fnv1a64(w.data(), w.size());
}

TEST(FaithfulDefaults, DdqnWeightsAfterUpdatesMatchThePreImprovementChecksum) {
  EXPECT_EQ(OnlineWeightsAfterUpdates("env { kind: \"dcs\" }", 0, 5, 12),
            566642226355934438ULL);
  EXPECT_EQ(OnlineWeightsAfterUpdates("env { kind: \"ccs\" }", 0, 7, 6),
            4336113914719353118ULL);
}

TEST(FaithfulDefaults, DdpgWeightsAfterUpdatesMatchThePreImprovementChecksum) {
  EXPECT_EQ(OnlineWeightsAfterUpdates(
                "env { kind: \"ccs-cont\" } learner { algorithm: \"ddpg\" }", 3, 0, 6),
            14293483353570914447ULL);
}

// ---- learner.threads ----

// The online weights after `updates` updates on the same random batches as
// OnlineWeightsAfterUpdates, with `threads` threads; without the conv biases, whose true
// gradient is 0 under batch norm (it subtracts them again), so that their gradient is
// rounding noise, which RMSProp scales up to full steps.
std::vector<float> WeightsAfterUpdates(const std::string& config_text, int threads,
                                       int action_dim, int num_actions, int updates) {
  ExperimentConfig config = TestConfig(config_text);
  config.mutable_learner()->set_threads(threads);
  auto core = LearnerCore::Create(config);
  EXPECT_TRUE(core.ok()) << core.status().ToString();
  if (!core.ok()) return {};
  for (int k = 0; k < updates; ++k) {
    auto u = (*core)->Update(RandomBatch(32, action_dim, num_actions, 1000 + k));
    EXPECT_TRUE(u.ok()) << u.status().ToString();
  }
  const nn::LearnerState state = (*core)->Snapshot();
  std::vector<float> values;
  for (const nn::TensorValue& t : state.networks[0].params) {
    if (t.name.rfind("conv", 0) == 0 && t.name.find("/bias") != std::string::npos) continue;
    values.insert(values.end(), t.data.begin(), t.data.end());
  }
  return values;
}

// ||a - b|| / ||a - start||: how far two runs are apart, as a share of how far they moved.
double ApartOverMoved(const std::vector<float>& a, const std::vector<float>& b,
                      const std::vector<float>& start) {
  double apart = 0, moved = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    apart += (double(a[i]) - b[i]) * (double(a[i]) - b[i]);
    moved += (double(a[i]) - start[i]) * (double(a[i]) - start[i]);
  }
  return std::sqrt(apart / moved);
}

const char* const kThreadedConfigs[][2] = {
    {"ddqn", "env { kind: \"dcs\" }"},
    {"dueling", "env { kind: \"ccs\" } learner { dueling: true }"},
    {"ddpg", "env { kind: \"ccs-cont\" } learner { algorithm: \"ddpg\" }"},
    {"td3", "env { kind: \"ccs-cont\" } learner { algorithm: \"ddpg\" td3: true }"},
};

int ActionDimOf(const std::string& name) { return name == "ddpg" || name == "td3" ? 3 : 0; }
int ActionsOf(const std::string& name) {
  return name == "ddqn" ? 5 : ActionDimOf(name) > 0 ? 0 : 7;
}

TEST(LearnerThreads, AFixedThreadCountTrainsTheSameWeightsEveryTime) {
  for (const auto& [name, text] : kThreadedConfigs) {
    const auto a = WeightsAfterUpdates(text, 2, ActionDimOf(name), ActionsOf(name), 6);
    const auto b = WeightsAfterUpdates(text, 2, ActionDimOf(name), ActionsOf(name), 6);
    ASSERT_FALSE(a.empty()) << name;
    EXPECT_TRUE(a == b) << name;
  }
}

// Threads change the order of some float sums (batch-norm statistics, weight gradients),
// so runs of different thread counts part by rounding, which training then amplifies, as
// between any two float implementations of the same update (a float32 and a float64
// reference part as fast). After one update the difference is rounding (under 1e-4 of the
// step); after 100 the two are still much closer to each other than to where they
// started: measured 6-7% of the distance moved for DDQN and dueling, 24-29% for DDPG and
// TD3, whose critic learns at 1e-2.
TEST(LearnerThreads, TwoThreadsStayWithinRoundingOfOne) {
  for (const auto& [name, text] : kThreadedConfigs) {
    const bool ddpg = ActionDimOf(name) > 0;
    const auto start = WeightsAfterUpdates(text, 1, ActionDimOf(name), ActionsOf(name), 0);
    for (int updates : {1, 100}) {
      const auto one = WeightsAfterUpdates(text, 1, ActionDimOf(name), ActionsOf(name), updates);
      const auto two = WeightsAfterUpdates(text, 2, ActionDimOf(name), ActionsOf(name), updates);
      ASSERT_EQ(one.size(), two.size()) << name;
      const double r = ApartOverMoved(two, one, start);
      std::printf("%s: after %d update(s), threads 2 vs 1 apart by %.3g of the distance moved\n",
                  name, updates, r);
      EXPECT_LT(r, updates == 1 ? 1e-4 : ddpg ? 0.45 : 0.15) << name << " after " << updates;
      if (updates == 100) {
        EXPECT_FALSE(one == two) << name << ": the two-thread path did not run";
      }
    }
  }
}

TEST(LearnerThreads, AutoGivesEveryCoreUnlessActorsRunUnthrottled) {
  EXPECT_EQ(LearnerThreads(TestConfig(""), 2), 2);
  EXPECT_EQ(LearnerThreads(TestConfig(""), 1), 1);
  EXPECT_EQ(LearnerThreads(TestConfig("learner { threads: 3 }"), 2), 3);
  EXPECT_EQ(LearnerThreads(TestConfig("replay { samples_per_insert: 0 } run { actors: 2 }"), 8), 6);
  EXPECT_EQ(LearnerThreads(TestConfig("replay { samples_per_insert: 0 } run { actors: 4 }"), 2), 1);
}

// ---- learner.dueling ----

// A learner after `updates` random batches (DCS-shaped by default; action_dim 3 and
// num_actions 0 for ccs-cont).
std::unique_ptr<LearnerCore> Trained(const std::string& text, int updates, std::uint64_t seed0,
                                     int action_dim = 0, int num_actions = 5) {
  auto core = LearnerCore::Create(TestConfig(text));
  EXPECT_TRUE(core.ok()) << core.status().ToString();
  for (int k = 0; k < updates; ++k) {
    auto u = (*core)->Update(RandomBatch(8, action_dim, num_actions, seed0 + k));
    EXPECT_TRUE(u.ok()) << u.status().ToString();
  }
  return std::move(core).value();
}

// What the final report and `camrl eval` do with a checkpoint of `state`: load the agent its
// algorithm names and evaluate it. Its episodes must end where the core's greedy agent's do.
void ExpectCheckpointEvaluatesLikeTheCore(LearnerCore& core, const nn::LearnerState& state,
                                          env::EnvKind kind, const std::string& tag) {
  const std::string path = TempPath(tag + ".ckpt");
  ASSERT_TRUE(checkpoint::SaveCheckpointFile(path, state).ok());
  auto agent = core.algorithm() == "ddqn" ? LoadDqnAgent(path, kind) : LoadDdpgAgent(path, kind);
  std::filesystem::remove(path);
  ASSERT_TRUE(agent.ok()) << agent.status().ToString();
  auto data = env::testing::MakeTestEnvData(2);
  env::EvalOptions o;
  o.episodes = 20;
  o.batch = 10;
  auto mine = core.Evaluate(data, o);
  auto theirs = env::Evaluate(kind, data, **agent, o);
  ASSERT_TRUE(mine.ok() && theirs.ok());
  ASSERT_EQ(mine->final_states.size(), theirs->final_states.size());
  for (std::size_t i = 0; i < mine->final_states.size(); ++i) {
    const env::EnvState &a = mine->final_states[i], &b = theirs->final_states[i];
    EXPECT_TRUE(a.tilt == b.tilt && a.pan == b.pan && a.cx == b.cx && a.cy == b.cy && a.z == b.z)
        << tag << ": episode " << i << " ends elsewhere";
  }
}

const char* kDueling = "env { kind: \"dcs\" } learner { dueling: true }";

TEST(DuelingLearner, BroadcastIsAPlainHeadThatComputesTheOnlineQ) {
  auto core = Trained(kDueling, 3, 10);
  // What an actor does with the payload: build the plain network from the config and load.
  nn::QNetworkOptions plain;
  plain.outputs = 5;
  nn::QNetwork actor_net(plain, 123);
  const std::string payload = core->SerializeOnlineWeights(4);
  ASSERT_TRUE(checkpoint::LoadWeights(payload, &actor_net).ok());
  EXPECT_EQ(core->architecture_hash(), actor_net.signature_hash());
  transport::SampleBatch b = RandomBatch(6, 0, 5, 77);
  std::vector<float> mine(6 * 5), theirs(6 * 5);
  auto snap = core->Snapshot();
  auto online = QNetworkFromWeights(snap.networks[0]);
  ASSERT_TRUE(online.ok()) << online.status().ToString();
  EXPECT_TRUE((*online)->options().dueling);
  (*online)->Predict(nn::Observations::Frames(b.obs.data(), 6), mine.data());
  actor_net.Predict(nn::Observations::Frames(b.obs.data(), 6), theirs.data());
  for (int i = 0; i < 30; ++i) EXPECT_NEAR(theirs[i], mine[i], 1e-5 * (1 + std::fabs(mine[i])));
}

TEST(DuelingLearner, CheckpointEvaluatesThroughTheDqnAgentLikeTheLearner) {
  auto core = Trained(kDueling, 3, 20);
  ExpectCheckpointEvaluatesLikeTheCore(*core, core->Snapshot(), env::EnvKind::kDcs, "dueling");
}

TEST(DuelingLearner, CheckpointOfOneHeadKindDoesNotRestoreIntoTheOther) {
  auto dueling = Trained(kDueling, 1, 30);
  auto plain = Trained("env { kind: \"dcs\" }", 1, 30);
  Status s = plain->Restore(dueling->Snapshot());
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("dueling head"), std::string::npos) << s.message();
  EXPECT_NE(s.message().find("plain head"), std::string::npos) << s.message();
  s = dueling->Restore(plain->Snapshot());
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("file has a plain head"), std::string::npos) << s.message();
  EXPECT_EQ(dueling->step(), 1);
}

// ---- learner.augment ----

std::string WeightsAfter(const std::string& text, const std::vector<transport::SampleBatch>& batches) {
  auto core = LearnerCore::Create(TestConfig(text));
  EXPECT_TRUE(core.ok()) << core.status().ToString();
  for (const auto& b : batches) EXPECT_TRUE((*core)->Update(b).ok());
  return (*core)->SerializeOnlineWeights(1);
}

std::vector<transport::SampleBatch> Batches(int count, std::uint64_t seed) {
  std::vector<transport::SampleBatch> out;
  for (int k = 0; k < count; ++k) out.push_back(RandomBatch(8, 0, 5, seed + k));
  return out;
}

const char* kShift = "env { kind: \"dcs\" } learner { augment: \"shift\" augment_pad: 4 }";

TEST(AugmentLearner, ShiftChangesTrainingAndIsDeterministicForTheSeed) {
  const auto batches = Batches(3, 40);
  const std::string plain = WeightsAfter("env { kind: \"dcs\" }", batches);
  const std::string a = WeightsAfter(kShift, batches);
  EXPECT_EQ(a, WeightsAfter(kShift, batches));
  EXPECT_NE(a, plain);
  EXPECT_NE(a, WeightsAfter("env { kind: \"dcs\" } learner { augment: \"shift\" seed: 2 }", batches));
}

TEST(AugmentLearner, ShiftTouchesOnlyTheFrames) {
  // A shift of a uniform frame is the frame itself: with such batches the augmented learner
  // must end with exactly the plain learner's weights (no other RNG stream or input moved).
  auto batches = Batches(3, 50);
  for (auto& b : batches) {
    for (std::size_t i = 0; i < b.obs.size(); ++i) b.obs[i] = static_cast<std::uint8_t>(i / kFrameBytes * 40 + i % 3);
    for (std::size_t i = 0; i < b.next_obs.size(); ++i) b.next_obs[i] = static_cast<std::uint8_t>(i / kFrameBytes * 30 + i % 3);
  }
  EXPECT_EQ(WeightsAfter(kShift, batches), WeightsAfter("env { kind: \"dcs\" }", batches));
}

TEST(AugmentLearner, ResumedRunAugmentsLikeAnUninterruptedOne) {
  const auto batches = Batches(4, 60);
  auto first = LearnerCore::Create(TestConfig(kShift));
  ASSERT_TRUE(first.ok());
  for (int k = 0; k < 2; ++k) ASSERT_TRUE((*first)->Update(batches[k]).ok());
  auto resumed = LearnerCore::Create(TestConfig(kShift));
  ASSERT_TRUE(resumed.ok());
  ASSERT_TRUE((*resumed)->Restore((*first)->Snapshot()).ok());
  for (int k = 2; k < 4; ++k) ASSERT_TRUE((*resumed)->Update(batches[k]).ok());
  EXPECT_EQ((*resumed)->SerializeOnlineWeights(1), WeightsAfter(kShift, batches));
}

// ---- learner.td3 ----

const char* kTd3 = "env { kind: \"ccs-cont\" } learner { algorithm: \"ddpg\" td3: true }";

std::unique_ptr<LearnerCore> TrainedContinuous(const std::string& text, int updates, std::uint64_t seed0) {
  return Trained(text, updates, seed0, /*action_dim=*/3, /*num_actions=*/0);
}

TEST(Td3Learner, BroadcastIsASingleCriticNetworkThatActsLikeTheOnlineActor) {
  auto core = TrainedContinuous(kTd3, 3, 10);
  // What an actor does with the payload: build the plain actor-critic from the config, load.
  nn::ActorCritic actor_net(nn::ActorCriticOptions{}, 123);
  const std::string payload = core->SerializeOnlineWeights(4);
  ASSERT_TRUE(checkpoint::LoadWeights(payload, &actor_net).ok());
  EXPECT_EQ(core->architecture_hash(), actor_net.signature_hash());
  auto online = ActorCriticFromWeights(core->Snapshot().networks[0]);
  ASSERT_TRUE(online.ok()) << online.status().ToString();
  EXPECT_TRUE((*online)->options().twin_critic);
  transport::SampleBatch b = RandomBatch(6, 3, 0, 77);
  std::vector<float> mine(6 * 3), theirs(6 * 3);
  (*online)->Act(nn::Observations::Frames(b.obs.data(), 6), mine.data());
  actor_net.Act(nn::Observations::Frames(b.obs.data(), 6), theirs.data());
  EXPECT_EQ(mine, theirs);
}

TEST(Td3Learner, CheckpointEvaluatesThroughTheDdpgAgentLikeTheLearner) {
  auto core = TrainedContinuous(kTd3, 3, 20);
  ExpectCheckpointEvaluatesLikeTheCore(*core, core->Snapshot(), env::EnvKind::kCcsCont, "td3");
}

TEST(Td3Learner, TrainsDifferentlyFromDdpgAndCheckpointsDoNotCross) {
  auto td3 = TrainedContinuous(kTd3, 2, 30);
  auto ddpg = TrainedContinuous("env { kind: \"ccs-cont\" } learner { algorithm: \"ddpg\" }", 2, 30);
  EXPECT_NE(td3->architecture_hash(), 0u);
  Status s = ddpg->Restore(td3->Snapshot());
  EXPECT_FALSE(s.ok());
  s = td3->Restore(ddpg->Snapshot());
  EXPECT_FALSE(s.ok());
  EXPECT_EQ(td3->step(), 2);
}

TEST(Td3Learner, IsRejectedForDdqn) {
  // Past the config validator (which rejects it too), the learner itself refuses.
  ExperimentConfig c = TestConfig("env { kind: \"ccs\" }");
  c.mutable_learner()->set_td3(true);
  auto core = LearnerCore::Create(c);
  ASSERT_FALSE(core.ok());
  EXPECT_NE(core.status().message().find("td3"), std::string::npos) << core.status().message();
}

// ---- learner.eval_target ----

// tau 0.5 so that after a few updates the target is neither the online net nor the init.
const char* kEvalTargetDdpg =
    "env { kind: \"ccs-cont\" } learner { algorithm: \"ddpg\" tau: 0.5 eval_target: true }";
const char* kEvalTargetDdqn = "env { kind: \"ccs\" } learner { tau: 0.5 eval_target: true }";

std::vector<float> ActionsOf(const nn::NetworkWeights& w, const transport::SampleBatch& b, int n) {
  auto net = ActorCriticFromWeights(w);
  EXPECT_TRUE(net.ok()) << net.status().ToString();
  std::vector<float> a(std::size_t(n) * 3);
  (*net)->Act(nn::Observations::Frames(b.obs.data(), n), a.data());
  return a;
}

// An agent's continuous actions on b's first n frames, flattened.
template <typename Agent>
std::vector<float> AgentActions(Agent& agent, const transport::SampleBatch& b, int n) {
  env::AgentInput in;
  in.kind = env::EnvKind::kCcsCont;
  in.n = n;
  in.frames = b.obs.data();
  std::vector<env::Action> acts(static_cast<std::size_t>(n));
  EXPECT_TRUE(agent.Act(in, acts.data()).ok());
  std::vector<float> a;
  for (const env::Action& act : acts) a.insert(a.end(), act.continuous.begin(), act.continuous.end());
  return a;
}

TEST(EvalTargetLearner, DdpgEvaluatesTheTargetActorAndItsCheckpointSaysSo) {
  auto core = TrainedContinuous(kEvalTargetDdpg, 4, 40);
  const nn::LearnerState snap = core->Snapshot();
  ASSERT_EQ(snap.networks.size(), 2u);
  ASSERT_EQ(snap.networks[1].role, "target");
  EXPECT_EQ(snap.extra.at(kEvalNetworkKey), "target");

  transport::SampleBatch b = RandomBatch(6, 3, 0, 78);
  const std::vector<float> target = ActionsOf(snap.networks[1], b, 6);
  const std::vector<float> online = ActionsOf(snap.networks[0], b, 6);
  EXPECT_NE(target, online);
  EXPECT_EQ(AgentActions(core->greedy_agent(), b, 6), target);

  // The final report and `camrl eval` load the checkpoint: they must see the same network.
  ExpectCheckpointEvaluatesLikeTheCore(*core, snap, env::EnvKind::kCcsCont, "evaltarget");
  const std::string path = TempPath("evaltarget_act.ckpt");
  ASSERT_TRUE(checkpoint::SaveCheckpointFile(path, snap).ok());
  auto agent = LoadDdpgAgent(path, env::EnvKind::kCcsCont);
  std::filesystem::remove(path);
  ASSERT_TRUE(agent.ok()) << agent.status().ToString();
  EXPECT_EQ(AgentActions(**agent, b, 6), target);

  // Without the option nothing changes: the online actor, and no key in the checkpoint.
  auto plain = TrainedContinuous("env { kind: \"ccs-cont\" } learner { algorithm: \"ddpg\" tau: 0.5 }", 4, 40);
  EXPECT_EQ(plain->Snapshot().extra.count(kEvalNetworkKey), 0u);
  // Same seeds and batches: the same online network.
  EXPECT_EQ(AgentActions(plain->greedy_agent(), b, 6), online);
}

TEST(EvalTargetLearner, DdqnEvaluatesTheTargetQNetworkThroughItsCheckpoint) {
  auto core = Trained(kEvalTargetDdqn, 4, 50, /*action_dim=*/0, /*num_actions=*/7);
  nn::LearnerState snap = core->Snapshot();
  ExpectCheckpointEvaluatesLikeTheCore(*core, snap, env::EnvKind::kCcs, "evaltarget_q");

  // The Q values the loaded agent acts on are the target network's, not the online one's.
  transport::SampleBatch b = RandomBatch(4, 0, 7, 79);
  std::vector<float> q_target(4 * 7), q_online(4 * 7);
  auto target = QNetworkFromWeights(snap.networks[1]);
  auto online = QNetworkFromWeights(snap.networks[0]);
  ASSERT_TRUE(target.ok() && online.ok());
  (*target)->Predict(nn::Observations::Frames(b.obs.data(), 4), q_target.data());
  (*online)->Predict(nn::Observations::Frames(b.obs.data(), 4), q_online.data());
  EXPECT_NE(q_target, q_online);

  // A checkpoint naming a network it does not have, or an unknown one, is refused by name.
  const std::string path = TempPath("evaltarget_bad.ckpt");
  snap.extra[kEvalNetworkKey] = "average";
  ASSERT_TRUE(checkpoint::SaveCheckpointFile(path, snap).ok());
  auto bad = LoadDqnAgent(path, env::EnvKind::kCcs);
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find("eval network 'average'"), std::string::npos)
      << bad.status().message();
  snap.extra[kEvalNetworkKey] = "target";
  snap.networks.pop_back();
  ASSERT_TRUE(checkpoint::SaveCheckpointFile(path, snap).ok());
  auto missing = LoadDqnAgent(path, env::EnvKind::kCcs);
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.status().message().find("no 'target' network"), std::string::npos)
      << missing.status().message();
  std::filesystem::remove(path);
}

// ---- learner.eval_ema_tau ----

// Every tensor of `w` (parameters then buffers) flattened, in the checkpoint's order.
std::vector<double> Flat(const nn::NetworkWeights& w) {
  std::vector<double> out;
  for (const auto* group : {&w.params, &w.buffers}) {
    for (const nn::TensorValue& t : *group) out.insert(out.end(), t.data.begin(), t.data.end());
  }
  return out;
}

const nn::NetworkWeights& Role(const nn::LearnerState& s, const std::string& role) {
  for (const nn::NetworkWeights& w : s.networks) {
    if (w.role == role) return w;
  }
  ADD_FAILURE() << "no network '" << role << "'";
  return s.networks.front();
}

// tau 0.25: updates 1-4 take the running mean (1/t >= tau), from update 5 on the EMA.
const char* kEmaDdpg =
    "env { kind: \"ccs-cont\" } learner { algorithm: \"ddpg\" eval_ema_tau: 0.25 }";

TEST(EvalEmaLearner, DdpgAveragesTheOnlineNetworksRunningMeanThenExponential) {
  auto core = LearnerCore::Create(TestConfig(kEmaDdpg));
  ASSERT_TRUE(core.ok()) << core.status().ToString();
  std::vector<double> expected;
  for (int t = 1; t <= 7; ++t) {
    ASSERT_TRUE((*core)->Update(RandomBatch(8, 3, 0, 300 + t)).ok());
    const nn::LearnerState snap = (*core)->Snapshot();
    ASSERT_EQ(snap.networks.size(), 3u);
    const std::vector<double> online = Flat(Role(snap, "online"));
    const double tau = std::max(0.25, 1.0 / t);
    if (expected.empty()) expected.assign(online.size(), 0.0);
    for (std::size_t i = 0; i < online.size(); ++i) expected[i] = tau * online[i] + (1 - tau) * expected[i];
    const std::vector<double> ema = Flat(Role(snap, kEmaRole));
    ASSERT_EQ(ema.size(), expected.size());
    double worst = 0;
    for (std::size_t i = 0; i < ema.size(); ++i) worst = std::max(worst, std::abs(ema[i] - expected[i]));
    EXPECT_LT(worst, 1e-4) << "update " << t;
    if (t == 1) {
      EXPECT_EQ(ema, online);  // tau_1 = 1: the first average is the network itself
    } else {
      EXPECT_NE(ema, online) << "update " << t;
    }
    EXPECT_EQ(snap.extra.at(kEvalNetworkKey), kEmaRole);
  }
}

TEST(EvalEmaLearner, DdpgEvaluatesTheAverageAndItsCheckpointDoesToo) {
  auto core = TrainedContinuous(kEmaDdpg, 6, 320);
  const nn::LearnerState snap = core->Snapshot();
  transport::SampleBatch b = RandomBatch(6, 3, 0, 81);
  const std::vector<float> ema = ActionsOf(Role(snap, kEmaRole), b, 6);
  EXPECT_NE(ema, ActionsOf(Role(snap, "online"), b, 6));
  EXPECT_NE(ema, ActionsOf(Role(snap, "target"), b, 6));
  EXPECT_EQ(AgentActions(core->greedy_agent(), b, 6), ema);
  ExpectCheckpointEvaluatesLikeTheCore(*core, snap, env::EnvKind::kCcsCont, "evalema");
}

// `camrl eval --network ROLE`: any network of the checkpoint, not only the one it names.
TEST(EvalEmaLearner, AnyNetworkOfTheCheckpointCanBeEvaluatedByItsRole) {
  auto core = TrainedContinuous(kEmaDdpg, 6, 330);
  const nn::LearnerState snap = core->Snapshot();
  const std::string path = TempPath("evalema_roles.ckpt");
  ASSERT_TRUE(checkpoint::SaveCheckpointFile(path, snap).ok());
  transport::SampleBatch b = RandomBatch(6, 3, 0, 82);
  for (const char* role : {"online", "target", kEmaRole}) {
    auto agent = LoadDdpgAgent(path, env::EnvKind::kCcsCont, role);
    ASSERT_TRUE(agent.ok()) << role << ": " << agent.status().ToString();
    EXPECT_EQ(AgentActions(**agent, b, 6), ActionsOf(Role(snap, role), b, 6)) << role;
  }
  auto named = LoadDdpgAgent(path, env::EnvKind::kCcsCont, "");
  ASSERT_TRUE(named.ok());
  EXPECT_EQ(AgentActions(**named, b, 6), ActionsOf(Role(snap, kEmaRole), b, 6));

  auto bogus = LoadDdpgAgent(path, env::EnvKind::kCcsCont, "average");
  ASSERT_FALSE(bogus.ok());
  EXPECT_NE(bogus.status().message().find("--network 'average'"), std::string::npos)
      << bogus.status().message();
  std::filesystem::remove(path);

  // A checkpoint without the average says which networks it has.
  auto plain = Trained("env { kind: \"ccs\" }", 2, 331, /*action_dim=*/0, /*num_actions=*/7);
  ASSERT_TRUE(checkpoint::SaveCheckpointFile(path, plain->Snapshot()).ok());
  auto missing = LoadDqnAgent(path, env::EnvKind::kCcs, kEmaRole);
  std::filesystem::remove(path);
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.status().message().find("no 'ema' network (it has: online, target)"),
            std::string::npos)
      << missing.status().message();
}

TEST(EvalEmaLearner, RestoreResumesTheAverageExactlyAndRefusesAMismatchedCheckpoint) {
  auto a = TrainedContinuous(kEmaDdpg, 5, 340);
  auto b = LearnerCore::Create(TestConfig(kEmaDdpg));
  ASSERT_TRUE(b.ok());
  ASSERT_TRUE((*b)->Restore(a->Snapshot()).ok());
  for (int k = 0; k < 3; ++k) {  // the resumed learner goes on exactly as the first one
    ASSERT_TRUE(a->Update(RandomBatch(8, 3, 0, 350 + k)).ok());
    ASSERT_TRUE((*b)->Update(RandomBatch(8, 3, 0, 350 + k)).ok());
  }
  EXPECT_EQ(Flat(Role(a->Snapshot(), kEmaRole)), Flat(Role((*b)->Snapshot(), kEmaRole)));

  auto plain = TrainedContinuous("env { kind: \"ccs-cont\" } learner { algorithm: \"ddpg\" }", 2, 360);
  EXPECT_EQ(plain->Snapshot().networks.size(), 2u);
  EXPECT_EQ(plain->Snapshot().extra.count(kEvalNetworkKey), 0u);
  Status s = plain->Restore(a->Snapshot());
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("set learner.eval_ema_tau"), std::string::npos) << s.message();
  s = (*b)->Restore(plain->Snapshot());
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("no 'ema' network"), std::string::npos) << s.message();
  EXPECT_EQ((*b)->step(), 8);  // refused: unchanged
  EXPECT_EQ(plain->step(), 2);
}

TEST(EvalEmaLearner, DdqnEvaluatesTheAverageThroughItsCheckpoint) {
  auto core = Trained("env { kind: \"ccs\" } learner { eval_ema_tau: 0.25 }", 6, 370,
                      /*action_dim=*/0, /*num_actions=*/7);
  const nn::LearnerState snap = core->Snapshot();
  ExpectCheckpointEvaluatesLikeTheCore(*core, snap, env::EnvKind::kCcs, "evalema_q");
  transport::SampleBatch b = RandomBatch(4, 0, 7, 82);
  std::vector<float> q_ema(4 * 7), q_online(4 * 7);
  auto ema = QNetworkFromWeights(Role(snap, kEmaRole));
  auto online = QNetworkFromWeights(Role(snap, "online"));
  ASSERT_TRUE(ema.ok() && online.ok());
  (*ema)->Predict(nn::Observations::Frames(b.obs.data(), 4), q_ema.data());
  (*online)->Predict(nn::Observations::Frames(b.obs.data(), 4), q_online.data());
  EXPECT_NE(q_ema, q_online);
}

TEST(EvalScore, SumsTheTwoErrorsOfTheKind) {
  env::EvalResult r;
  r.kind = env::EnvKind::kDcs;
  r.tilt_error_deg = 3;
  r.pan_error_deg = 4;
  r.position_error_px = 100;
  EXPECT_DOUBLE_EQ(EvalScore(r), 7);
  r.kind = env::EnvKind::kCcs;
  r.zoom_error_px = 5;
  EXPECT_DOUBLE_EQ(EvalScore(r), 105);
}

}  // namespace
}  // namespace camrl::learner
