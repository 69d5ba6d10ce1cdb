// The update rules: Double-DQN targets and steps, DDPG's actor direction, supervised
// fitting, determinism and snapshot/restore.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "common/frame.h"
#include "common/nn/ddpg_learner.h"
#include "common/nn/ddqn_learner.h"
#include "common/nn/losses.h"
#include "common/nn/pose_regressor.h"

namespace camrl::nn {
namespace {

std::vector<std::uint8_t> RandomFrames(int n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::vector<std::uint8_t> f(std::size_t(n) * kFrameBytes);
  for (auto& v : f) v = static_cast<std::uint8_t>(rng() & 0xff);
  return f;
}

// Makes the Q output independent of the input: last kernel 0, bias = q.
void SetConstantQ(QNetwork* net, const std::vector<float>& q) {
  const TensorInfo* k = net->params().Find("q/kernel");
  const TensorInfo* b = net->params().Find("q/bias");
  std::fill(net->params().data(k->offset), net->params().data(k->offset) + k->size, 0.f);
  std::copy(q.begin(), q.end(), net->params().data(b->offset));
}

DdqnOptions SmallDdqn(int actions) {
  DdqnOptions o;
  o.network.outputs = actions;
  return o;
}

TEST(DdqnTest, TargetIsRewardPlusDiscountedTargetValueOfOnlineArgmax) {
  DdqnLearner learner(SmallDdqn(3));
  SetConstantQ(&learner.online(), {1.f, 3.f, 2.f});     // online argmax at s': action 1
  SetConstantQ(&learner.target(), {10.f, 20.f, 30.f});  // target evaluates action 1: 20
  auto s = RandomFrames(2, 1), s2 = RandomFrames(2, 2);
  std::int32_t actions[2] = {0, 2};
  float rewards[2] = {0.5f, -1.f}, discounts[2] = {0.95f, 0.f};  // second is terminal
  DdqnBatch batch{s.data(), actions, rewards, s2.data(), discounts, 2};
  float y[2];
  learner.ComputeTargets(batch, y);
  EXPECT_FLOAT_EQ(y[0], 0.5f + 0.95f * 20.f);  // plain DQN would use max = 30
  EXPECT_FLOAT_EQ(y[1], -1.f);
  // Loss of the update: Huber(Q(s, a) - y) with Q(s, .) = (1, 3, 2).
  const DdqnStats st = learner.Update(batch);
  const double x0 = 1.0 - 19.5, x1 = 2.0 - (-1.0);
  EXPECT_NEAR(st.loss, ((std::fabs(x0) - 0.5) + (std::fabs(x1) - 0.5)) / 2, 1e-4);
  EXPECT_NEAR(st.mean_q, 3.f, 1e-5);
  EXPECT_EQ(learner.step(), 1);

  DdqnOptions plain = SmallDdqn(3);
  plain.double_q = false;
  DdqnLearner dqn(plain);
  SetConstantQ(&dqn.online(), {1.f, 3.f, 2.f});
  SetConstantQ(&dqn.target(), {10.f, 20.f, 30.f});
  dqn.ComputeTargets(batch, y);
  EXPECT_FLOAT_EQ(y[0], 0.5f + 0.95f * 30.f);
}

TEST(DdqnTest, UpdateMovesTakenActionTowardTargetAndSoftUpdatesTarget) {
  DdqnOptions o = SmallDdqn(3);
  o.optimizer.learning_rate = 1e-3f;
  DdqnLearner learner(o);
  auto s = RandomFrames(8, 3), s2 = RandomFrames(8, 4);
  std::vector<std::int32_t> actions(8, 1);
  std::vector<float> rewards(8, 5.f), discounts(8, 0.f);  // y = 5 for every sample
  DdqnBatch batch{s.data(), actions.data(), rewards.data(), s2.data(), discounts.data(), 8};
  const FloatBuffer target_before = learner.target().params().values();
  std::vector<float> q(8 * 3);
  learner.QValues(Observations::Frames(s.data(), 8), q.data());
  double before = 0;
  for (int i = 0; i < 8; ++i) before += std::fabs(q[i * 3 + 1] - 5.f);
  float first_loss = 0, last_loss = 0;
  for (int it = 0; it < 30; ++it) {
    const float l = learner.Update(batch).loss;
    if (it == 0) first_loss = l;
    last_loss = l;
  }
  EXPECT_LT(last_loss, first_loss);
  learner.QValues(Observations::Frames(s.data(), 8), q.data());
  double after = 0;
  for (int i = 0; i < 8; ++i) after += std::fabs(q[i * 3 + 1] - 5.f);
  EXPECT_LT(after, before);
  // Target moved, but only by a little (tau 0.001 per update).
  const auto& online = learner.online().params().values();
  const auto& target = learner.target().params().values();
  double moved = 0, gap = 0;
  for (std::size_t i = 0; i < target.size(); ++i) {
    moved += std::fabs(target[i] - target_before[i]);
    gap += std::fabs(online[i] - target_before[i]);
  }
  EXPECT_GT(moved, 0.0);
  EXPECT_LT(moved, 0.05 * gap);
}

TEST(DdqnTest, SameSeedSameUpdatesGiveIdenticalWeights) {
  DdqnOptions o = SmallDdqn(5);
  o.network.trunk.regularization = Regularization::kBatchNormDropout;  // uses the RNG
  DdqnLearner a(o), b(o);
  auto s = RandomFrames(4, 5), s2 = RandomFrames(4, 6);
  std::vector<std::int32_t> actions = {0, 1, 2, 4};
  std::vector<float> rewards = {1, 0, 0.5f, 0.2f}, discounts(4, 0.95f);
  DdqnBatch batch{s.data(), actions.data(), rewards.data(), s2.data(), discounts.data(), 4};
  for (int i = 0; i < 3; ++i) {
    a.Update(batch);
    b.Update(batch);
  }
  EXPECT_EQ(a.online().params().values(), b.online().params().values());
  EXPECT_EQ(a.target().buffers().values(), b.target().buffers().values());
}

TEST(DdqnTest, RestoreFromSnapshotContinuesIdentically) {
  DdqnOptions o = SmallDdqn(5);
  o.network.trunk.regularization = Regularization::kBatchNormDropout;
  DdqnLearner a(o);
  auto s = RandomFrames(4, 7), s2 = RandomFrames(4, 8);
  std::vector<std::int32_t> actions = {0, 1, 2, 4};
  std::vector<float> rewards = {1, 0, 0.5f, 0.2f}, discounts(4, 0.95f);
  DdqnBatch batch{s.data(), actions.data(), rewards.data(), s2.data(), discounts.data(), 4};
  a.Update(batch);
  DdqnOptions other = o;
  other.seed = 99;  // different init: everything must come from the snapshot
  DdqnLearner b(other);
  ASSERT_TRUE(b.Restore(a.Snapshot()).ok());
  EXPECT_EQ(b.step(), 1);
  a.Update(batch);
  b.Update(batch);
  EXPECT_EQ(a.online().params().values(), b.online().params().values());
  EXPECT_EQ(a.target().params().values(), b.target().params().values());
}

TEST(DdqnTest, RestoreRejectsAnotherArchitectureAndLeavesLearnerUnchanged) {
  DdqnLearner five(SmallDdqn(5)), seven(SmallDdqn(7));
  const FloatBuffer before = seven.online().params().values();
  Status s = seven.Restore(five.Snapshot());
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("architecture mismatch"), std::string::npos) << s.message();
  EXPECT_NE(s.message().find("q_net(outputs=5"), std::string::npos) << s.message();
  EXPECT_NE(s.message().find("q_net(outputs=7"), std::string::npos) << s.message();
  EXPECT_EQ(seven.online().params().values(), before);
  LearnerState wrong = five.Snapshot();
  wrong.algorithm = "ddpg";
  EXPECT_FALSE(five.Restore(wrong).ok());
}

TEST(QNetworkFitTest, FitsASmallFixedRegressionTenfold) {
  QNetworkOptions qo;
  qo.outputs = 7;
  QNetwork net(qo, 11);
  const int n = 8;
  auto frames = RandomFrames(n, 12);
  std::mt19937 rng(13);
  std::normal_distribution<float> d(0.f, 1.f);
  Matrix target(7, n);
  for (Eigen::Index i = 0; i < target.size(); ++i) target.data()[i] = d(rng);
  OptimizerOptions oo;
  oo.kind = OptimizerKind::kAdam;
  oo.learning_rate = 1e-3f;
  Optimizer opt(oo, 0, net.params().size());
  Matrix grad;
  float first = 0, last = 0;
  Rng drop(1);
  for (int it = 0; it < 150; ++it) {
    const Matrix& q = net.Forward(Observations::Frames(frames.data(), n), Mode::kTrain, &drop);
    last = MseLoss(q, target, &grad);
    if (it == 0) first = last;
    net.params().ZeroGrad();
    net.Backward(grad);
    opt.Step(&net.params());
  }
  EXPECT_LT(last, first / 10) << "first " << first << " last " << last;
}

TEST(DdpgTest, ActorStepMovesTheActionTowardHigherQ) {
  DdpgOptions o;
  o.critic_optimizer.learning_rate = 0.f;  // freeze the critic: only the actor moves
  o.actor_optimizer.learning_rate = 1e-3f;
  o.network.output_init_stddev = 0.05f;
  DdpgLearner learner(o);
  const int n = 6;
  auto s = RandomFrames(n, 21), s2 = RandomFrames(n, 22);
  std::vector<float> actions(n * 3, 0.f), rewards(n, 1.f), discounts(n, 0.95f);
  DdpgBatch batch{s.data(), actions.data(), rewards.data(), s2.data(), discounts.data(), n};
  const std::vector<float> critic_before(learner.online().params().values().begin(),
                                         learner.online().params().values().begin() +
                                             learner.online().actor_begin());
  const DdpgStats first = learner.Update(batch);
  DdpgStats last = first;
  for (int i = 0; i < 10; ++i) last = learner.Update(batch);
  // Q(s, mu(s)) under the (frozen) critic went up.
  EXPECT_GT(last.mean_policy_q, first.mean_policy_q + 1e-4f)
      << first.mean_policy_q << " -> " << last.mean_policy_q;
  const std::vector<float> critic_after(learner.online().params().values().begin(),
                                        learner.online().params().values().begin() +
                                            learner.online().actor_begin());
  EXPECT_EQ(critic_before, critic_after);
}

TEST(DdpgTest, CriticLearnsTheTdTarget) {
  DdpgOptions o;
  o.critic_optimizer.learning_rate = 1e-3f;
  DdpgLearner learner(o);
  const int n = 8;
  auto s = RandomFrames(n, 23), s2 = RandomFrames(n, 24);
  std::vector<float> actions(n * 3, 0.3f), rewards(n, 2.f), discounts(n, 0.f);
  DdpgBatch batch{s.data(), actions.data(), rewards.data(), s2.data(), discounts.data(), n};
  const float first = learner.Update(batch).critic_loss;
  float last = first;
  for (int i = 0; i < 40; ++i) last = learner.Update(batch).critic_loss;
  EXPECT_LT(last, first / 4) << first << " -> " << last;
  std::vector<float> a(n * 3);
  learner.Act(Observations::Frames(s.data(), n), a.data());
  for (float v : a) EXPECT_LE(std::fabs(v), 1.f);
}

TEST(DdpgTest, RestoreFromSnapshotContinuesIdentically) {
  DdpgLearner a{DdpgOptions{}};
  const int n = 4;
  auto s = RandomFrames(n, 25), s2 = RandomFrames(n, 26);
  std::vector<float> actions(n * 3, -0.2f), rewards(n, 0.5f), discounts(n, 0.95f);
  DdpgBatch batch{s.data(), actions.data(), rewards.data(), s2.data(), discounts.data(), n};
  a.Update(batch);
  DdpgOptions other;
  other.seed = 7;
  DdpgLearner b(other);
  ASSERT_TRUE(b.Restore(a.Snapshot()).ok());
  a.Update(batch);
  b.Update(batch);
  EXPECT_EQ(a.online().params().values(), b.online().params().values());
}

// ---- learner.actor_preact_penalty ----

// An actor whose zoom command is pinned at tanh(20) = 1: under a frozen critic the policy
// gradient through the saturated tanh is exactly 0 in float, so without the penalty the
// command never moves; with it, each update pulls the pre-activation back toward 0.
TEST(DdpgTest, PreactPenaltyPullsASaturatedCommandOffTheBound) {
  auto zoom_bias_after = [](float penalty, int updates) {
    DdpgOptions o;
    o.critic_optimizer.learning_rate = 0.f;
    o.actor_optimizer.learning_rate = 1e-3f;
    o.preact_penalty = penalty;
    DdpgLearner learner(o);
    ParamSet& p = learner.online().params();
    const TensorInfo* k = p.Find("actor_out/kernel");
    const TensorInfo* b = p.Find("actor_out/bias");
    std::fill(p.data(k->offset), p.data(k->offset) + k->size, 0.f);
    p.data(b->offset)[2] = 20.f;
    const int n = 4;
    auto s = RandomFrames(n, 51), s2 = RandomFrames(n, 52);
    std::vector<float> actions(n * 3, 0.f), rewards(n, 1.f), discounts(n, 0.5f);
    DdpgBatch batch{s.data(), actions.data(), rewards.data(), s2.data(), discounts.data(), n};
    std::vector<float> bias;
    for (int i = 0; i < updates; ++i) {
      learner.Update(batch);
      bias.push_back(p.data(b->offset)[2]);
    }
    return bias;
  };
  for (float v : zoom_bias_after(0.f, 10)) EXPECT_EQ(v, 20.f);
  const std::vector<float> pulled = zoom_bias_after(1e-3f, 10);
  for (std::size_t i = 1; i < pulled.size(); ++i) EXPECT_LT(pulled[i], pulled[i - 1]) << i;
  EXPECT_LT(pulled.back(), 20.f - 0.01f);
}

// The penalty's gradient alone (zero policy gradient): with a zero output kernel u = bias
// in every column, so d/d(bias) of penalty * mean |u|^2 is 2 * penalty * bias.
TEST(DdpgTest, PreactPenaltyGradientIsTwicePenaltyTimesThePreactivation) {
  ActorCritic net(ActorCriticOptions{}, 3);
  ParamSet& p = net.params();
  const TensorInfo* k = p.Find("actor_out/kernel");
  const TensorInfo* b = p.Find("actor_out/bias");
  std::fill(p.data(k->offset), p.data(k->offset) + k->size, 0.f);
  const float u[3] = {0.5f, -2.f, 7.f};
  std::copy(u, u + 3, p.data(b->offset));
  const int n = 5;
  auto frames = RandomFrames(n, 53);
  const Matrix& f = net.ForwardTrunk(Observations::Frames(frames.data(), n), Mode::kTrain, nullptr);
  net.ForwardActor(f);
  p.ZeroGrad();
  net.BackwardActor(Matrix::Zero(3, n), 0.25f);
  for (int d = 0; d < 3; ++d) EXPECT_NEAR(p.grad(b->offset)[d], 2.f * 0.25f * u[d], 1e-5f) << d;
  for (std::size_t i = 0; i < net.actor_begin(); ++i) ASSERT_EQ(p.grads()[i], 0.f) << i;
}

// ---- learner.actor_trains_trunk ----

// -mean Q(s, mu(s)) through both of the trunk's paths to Q: the critic head reads the
// features directly and through the actor head. Fills p.grads()[0, trunk_end) (checked
// against a double-precision reference in network_test).
void PolicyGradientIntoTrunk(ActorCritic* net, const std::vector<std::uint8_t>& frames, int n) {
  const Matrix& f = net->ForwardTrunk(Observations::Frames(frames.data(), n), Mode::kTrain, nullptr);
  const Matrix& mu = net->ForwardActor(f);
  net->ForwardCritic(f, mu, 0);
  Matrix d_q = Matrix::Constant(1, n, -1.f / static_cast<float>(n));
  Matrix d_features, d_actions, d_actor_features;
  net->params().ZeroGrad();
  net->BackwardCritic(d_q, /*accumulate_params=*/false, &d_features, &d_actions, 0);
  net->BackwardActor(d_actions, 0.f, &d_actor_features);
  d_features += d_actor_features;
  net->BackwardTrunk(d_features);
}

// With the critic frozen (lr 0), the first update moves the trunk by exactly one RMSProp
// step of the actor's settings on the policy gradient alone: the critic's TD gradient,
// accumulated into the same range in the same update, does not leak into it. Without the
// option the frozen critic leaves the trunk where it was.
TEST(DdpgTest, ActorTrainsTrunkStepsTheTrunkOnThePolicyGradientOnly) {
  for (bool on : {false, true}) {
    DdpgOptions o;
    o.critic_optimizer.learning_rate = 0.f;
    o.actor_optimizer.learning_rate = 1e-4f;
    o.network.output_init_stddev = 0.3f;
    o.actor_trains_trunk = on;
    DdpgLearner learner(o);
    ActorCritic reference(o.network, o.seed);  // the learner's online network, before the step
    const int n = 4;
    auto s = RandomFrames(n, 63), s2 = RandomFrames(n, 64);
    std::vector<float> actions(n * 3, 0.5f), rewards(n, 3.f), discounts(n, 0.95f);
    DdpgBatch batch{s.data(), actions.data(), rewards.data(), s2.data(), discounts.data(), n};
    PolicyGradientIntoTrunk(&reference, s, n);
    const ParamSet& p = learner.online().params();
    const std::size_t end = learner.online().trunk_end();
    const std::vector<float> before(p.values().begin(), p.values().begin() + end);
    learner.Update(batch);
    int moved = 0;
    for (std::size_t i = 0; i < end; ++i) {
      const float g = reference.params().grads()[i];
      const float expected = on ? -1e-4f * g / (std::sqrt(0.1f * g * g) + 1e-7f) : 0.f;
      ASSERT_NEAR(p.values()[i] - before[i], expected, 2e-6f) << "on " << on << " index " << i;
      moved += p.values()[i] != before[i];
    }
    if (on) {
      EXPECT_GT(moved, static_cast<int>(end / 2));
    }
  }
}

// ---- learner.actor_warmup_updates ----

// During the actor's warm-up an update is the critic's alone: the learner matches, bit for
// bit, a twin whose actor optimizers have lr 0. The first update past it moves the actor.
TEST(DdpgTest, ActorWarmupStepsOnlyTheCriticUntilItEnds) {
  DdpgOptions o;
  o.actor_optimizer.learning_rate = 1e-4f;
  o.network.output_init_stddev = 0.3f;
  o.actor_trains_trunk = true;
  o.actor_warmup = 2;
  DdpgOptions frozen = o;
  frozen.actor_optimizer.learning_rate = 0.f;
  frozen.actor_warmup = 0;
  DdpgLearner learner(o), critic_only(frozen);
  const int n = 4;
  auto s = RandomFrames(n, 71), s2 = RandomFrames(n, 72);
  std::vector<float> actions(n * 3, 0.5f), rewards(n, 3.f), discounts(n, 0.95f);
  DdpgBatch batch{s.data(), actions.data(), rewards.data(), s2.data(), discounts.data(), n};
  const std::size_t actor_begin = learner.online().actor_begin();
  for (int u = 0; u < 3; ++u) {
    const std::vector<float> actor_before(learner.online().params().values().begin() + actor_begin,
                                          learner.online().params().values().end());
    learner.Update(batch);
    critic_only.Update(batch);
    const auto& p = learner.online().params().values();
    const std::vector<float> actor_after(p.begin() + actor_begin, p.end());
    if (u < 2) {
      ASSERT_EQ(p, critic_only.online().params().values()) << "update " << u;
      EXPECT_EQ(actor_after, actor_before) << "update " << u;
    } else {
      EXPECT_NE(actor_after, actor_before) << "the first update past the warm-up steps the actor";
      EXPECT_NE(p, critic_only.online().params().values());
    }
  }
}

// keras-rl's order (critic_steps_first): the actor's step is one RMSProp step on the
// policy gradient taken at the parameters the critic's step left, not at those the update
// started from. The reference is a twin learner whose actor (and actor-on-trunk) optimizer
// has lr 0, so after its update it holds exactly the critic-stepped parameters.
TEST(DdpgTest, CriticStepsFirstTakesThePolicyGradientAtTheSteppedParameters) {
  DdpgOptions o;
  o.actor_optimizer.learning_rate = 1e-4f;
  o.network.output_init_stddev = 0.3f;
  o.actor_trains_trunk = true;
  o.critic_steps_first = true;
  DdpgOptions frozen = o;
  frozen.actor_optimizer.learning_rate = 0.f;
  DdpgLearner learner(o), critic_only(frozen);
  const int n = 4;
  auto s = RandomFrames(n, 67), s2 = RandomFrames(n, 68);
  std::vector<float> actions(n * 3, 0.5f), rewards(n, 3.f), discounts(n, 0.95f);
  DdpgBatch batch{s.data(), actions.data(), rewards.data(), s2.data(), discounts.data(), n};
  ActorCritic at_start(o.network, o.seed);  // the online network before the update
  PolicyGradientIntoTrunk(&at_start, s, n);
  learner.Update(batch);
  critic_only.Update(batch);
  ActorCritic stepped(o.network, 0);
  stepped.CopyFrom(critic_only.online());
  PolicyGradientIntoTrunk(&stepped, s, n);
  const ParamSet& p = learner.online().params();
  const ParamSet& c = critic_only.online().params();
  const std::size_t trunk_end = learner.online().trunk_end();
  const std::size_t actor_begin = learner.online().actor_begin();
  auto rmsprop = [](float g) { return -1e-4f * g / (std::sqrt(0.1f * g * g) + 1e-7f); };
  int checked = 0, start_would_differ = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (i >= trunk_end && i < actor_begin) {  // the critic head: the actor never moves it
      ASSERT_EQ(p.values()[i], c.values()[i]) << "index " << i;
      continue;
    }
    const float step = p.values()[i] - c.values()[i];
    ASSERT_NEAR(step, rmsprop(stepped.params().grads()[i]), 2e-6f) << "index " << i;
    start_would_differ += std::abs(step - rmsprop(at_start.params().grads()[i])) > 2e-6f;
    ++checked;
  }
  EXPECT_EQ(checked, static_cast<int>(trunk_end + p.size() - actor_begin));
  // The check can tell the two orders apart: the gradient at the start differs in many places.
  EXPECT_GT(start_would_differ, checked / 20) << start_would_differ << " of " << checked;
}

// keras-rl's critic loss, 0.5 * mean (Q - y)^2: half the critic's gradient, the policy
// gradient unchanged. With an RMSProp epsilon far above sqrt(acc), a step is lr * g / eps,
// linear in g, so the critic-stepped parameters move half as far and the actor head (whose
// gradient, actor first, is taken before any step) moves the same.
TEST(DdpgTest, CriticHalfMseHalvesTheCriticsGradientOnly) {
  DdpgOptions o;
  o.network.output_init_stddev = 0.3f;
  o.critic_optimizer.epsilon = 1e6f;
  o.actor_optimizer.epsilon = 1e6f;
  o.critic_optimizer.learning_rate = 1e6f;
  o.actor_optimizer.learning_rate = 1e6f;
  DdpgOptions half = o;
  half.critic_loss_scale = 0.5f;
  DdpgLearner full_learner(o), half_learner(half);
  const int n = 4;
  auto s = RandomFrames(n, 71), s2 = RandomFrames(n, 72);
  std::vector<float> actions(n * 3, 0.5f), rewards(n, 3.f), discounts(n, 0.95f);
  DdpgBatch batch{s.data(), actions.data(), rewards.data(), s2.data(), discounts.data(), n};
  ActorCritic start(o.network, o.seed);
  const DdpgStats full_stats = full_learner.Update(batch);
  const DdpgStats half_stats = half_learner.Update(batch);
  EXPECT_FLOAT_EQ(full_stats.critic_loss, half_stats.critic_loss);  // reported unscaled
  const ParamSet& f = full_learner.online().params();
  const ParamSet& h = half_learner.online().params();
  const std::size_t actor_begin = full_learner.online().actor_begin();
  int critic_checked = 0;
  for (std::size_t i = 0; i < f.size(); ++i) {
    const float df = f.values()[i] - start.params().values()[i];
    const float dh = h.values()[i] - start.params().values()[i];
    if (i >= actor_begin) {
      ASSERT_FLOAT_EQ(dh, df) << "actor index " << i;
    } else if (std::abs(df) > 1e-4f) {
      ASSERT_NEAR(dh, 0.5f * df, 1e-3f * std::abs(df) + 1e-7f) << "critic-stepped index " << i;
      ++critic_checked;
    }
  }
  EXPECT_GT(critic_checked, static_cast<int>(actor_begin) / 2);
}

TEST(DdpgTest, ActorTrainsTrunkCheckpointsItsThirdOptimizerAndNamesAMismatch) {
  DdpgOptions o;
  o.actor_trains_trunk = true;
  DdpgLearner a(o);
  const int n = 4;
  auto s = RandomFrames(n, 65), s2 = RandomFrames(n, 66);
  std::vector<float> actions(n * 3, -0.2f), rewards(n, 0.5f), discounts(n, 0.95f);
  DdpgBatch batch{s.data(), actions.data(), rewards.data(), s2.data(), discounts.data(), n};
  a.Update(batch);
  const LearnerState snap = a.Snapshot();
  EXPECT_EQ(snap.optimizers.size(), 3u);
  DdpgLearner plain{DdpgOptions{}};
  const Status wrong = plain.Restore(snap);
  ASSERT_FALSE(wrong.ok());
  EXPECT_NE(wrong.message().find("learner.actor_trains_trunk true"), std::string::npos)
      << wrong.message();
  o.seed = 9;
  DdpgLearner b(o);
  ASSERT_TRUE(b.Restore(snap).ok());
  a.Update(batch);
  b.Update(batch);
  EXPECT_EQ(a.online().params().values(), b.online().params().values());
}

// ---- TD3 (learner.td3) ----

DdpgOptions Td3(float target_noise = 0.2f) {
  DdpgOptions o;
  o.td3 = true;
  o.network.twin_critic = true;
  o.target_noise = target_noise;
  return o;
}

std::vector<float> Slice(const ParamSet& p, const std::string& first, const std::string& last) {
  const TensorInfo* a = p.Find(first);
  const TensorInfo* b = p.Find(last);
  return std::vector<float>(p.data(a->offset), p.data(b->offset) + b->size);
}

TEST(Td3Test, ActorStepsEveryPolicyDelayUpdateAndBothCriticsEveryUpdate) {
  DdpgLearner learner(Td3());
  const int n = 4;
  auto s = RandomFrames(n, 41), s2 = RandomFrames(n, 42);
  std::vector<float> actions(n * 3, 0.4f), rewards(n, 1.f), discounts(n, 0.95f);
  DdpgBatch batch{s.data(), actions.data(), rewards.data(), s2.data(), discounts.data(), n};
  const ParamSet& p = learner.online().params();
  for (int k = 0; k < 4; ++k) {
    const auto actor = Slice(p, "actor_fc/kernel", "actor_out/bias");
    const auto c1 = Slice(p, "critic_fc/kernel", "critic_q/bias");
    const auto c2 = Slice(p, "critic2_fc/kernel", "critic2_q/bias");
    learner.Update(batch);
    EXPECT_EQ(actor != Slice(p, "actor_fc/kernel", "actor_out/bias"), k % 2 == 0) << "update " << k;
    EXPECT_NE(c1, Slice(p, "critic_fc/kernel", "critic_q/bias")) << "update " << k;
    EXPECT_NE(c2, Slice(p, "critic2_fc/kernel", "critic2_q/bias")) << "update " << k;
  }
  EXPECT_EQ(learner.step(), 4);
}

// Without smoothing noise the target is r + discount * min(Q1', Q2'): set the two target
// critics to constants 5 and 2 and the critic's loss after one update with a zero
// learning rate tells which one the target used.
TEST(Td3Test, TargetUsesTheSmallerTargetCritic) {
  DdpgOptions o = Td3(/*target_noise=*/0.f);
  o.critic_optimizer.learning_rate = 0.f;
  o.actor_optimizer.learning_rate = 0.f;
  DdpgLearner learner(o);
  auto constant = [](ParamSet* p, const std::string& layer, float v) {
    const TensorInfo* k = p->Find(layer + "/kernel");
    const TensorInfo* b = p->Find(layer + "/bias");
    std::fill(p->data(k->offset), p->data(k->offset) + k->size, 0.f);
    p->data(b->offset)[0] = v;
  };
  constant(&learner.target().params(), "critic_q", 5.f);
  constant(&learner.target().params(), "critic2_q", 2.f);
  constant(&learner.online().params(), "critic_q", 0.f);
  const int n = 3;
  auto s = RandomFrames(n, 43), s2 = RandomFrames(n, 44);
  std::vector<float> actions(n * 3, 0.f), rewards(n, 1.f), discounts(n, 0.5f);
  DdpgBatch batch{s.data(), actions.data(), rewards.data(), s2.data(), discounts.data(), n};
  const DdpgStats st = learner.Update(batch);
  // Online Q is 0; y = 1 + 0.5 * min(5, 2) = 2; MSE = 4 (5 would give 3.5^2 = 12.25).
  EXPECT_NEAR(st.critic_loss, 4.f, 1e-4);
  EXPECT_NEAR(st.mean_q, 0.f, 1e-6);
}

TEST(Td3Test, RestoreFromSnapshotContinuesIdentically) {
  DdpgLearner a(Td3());
  const int n = 4;
  auto s = RandomFrames(n, 45), s2 = RandomFrames(n, 46);
  std::vector<float> actions(n * 3, -0.2f), rewards(n, 0.5f), discounts(n, 0.95f);
  DdpgBatch batch{s.data(), actions.data(), rewards.data(), s2.data(), discounts.data(), n};
  a.Update(batch);
  DdpgOptions other = Td3();
  other.seed = 7;
  DdpgLearner b(other);
  ASSERT_TRUE(b.Restore(a.Snapshot()).ok());
  for (int k = 0; k < 2; ++k) {  // the second is a delayed (critic-only) update
    a.Update(batch);
    b.Update(batch);
  }
  EXPECT_EQ(a.online().params().values(), b.online().params().values());
  EXPECT_EQ(a.target().params().values(), b.target().params().values());
}

TEST(PoseRegressorTest, StepsReduceTheErrorAndPredictReturnsDegrees) {
  PoseRegressorOptions o;
  // No BN: inference output equals the trained one without waiting for running statistics.
  o.trunk.regularization = Regularization::kNone;
  o.optimizer.kind = OptimizerKind::kAdam;
  o.optimizer.learning_rate = 1e-3f;
  PoseRegressor pose(o);
  const int n = 6;
  auto frames = RandomFrames(n, 31);
  std::vector<float> truth = {-60, 90, -30, -45, 0, 0, 15, 30, 30, -90, 60, 45};
  const float first = pose.Step(Observations::Frames(frames.data(), n), truth.data());
  float last = first;
  for (int i = 0; i < 60; ++i) last = pose.Step(Observations::Frames(frames.data(), n), truth.data());
  EXPECT_LT(last, first / 5);
  std::vector<float> pred(n * 2);
  pose.Predict(Observations::Frames(frames.data(), n), pred.data());
  // Degrees, not normalised units: the squared error / 90^2 is the training loss (the
  // loss was taken before the last step, so allow some slack).
  double se = 0;
  for (int i = 0; i < n * 2; ++i) se += std::pow(pred[i] - truth[i], 2);
  EXPECT_LT(se / (n * 2) / (90.0 * 90.0), last * 1.5 + 1e-3);
  EXPECT_GT(se / (n * 2) / (90.0 * 90.0), last * 0.3);
}

}  // namespace
}  // namespace camrl::nn
