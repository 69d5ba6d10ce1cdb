// Whole-network gradient checks (Q network in every regularisation variant, actor-critic),
// input equivalences and signatures.
#include "common/nn/network.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <vector>

#include "common/frame.h"
#include "common/nn/grad_check.h"
#include "common/nn/reference_net.h"
#include "common/nn/trunk.h"

namespace camrl::nn {
namespace {

using testing::CheckGradient;
using testing::SampleIndices;

std::vector<std::uint8_t> RandomFrames(int n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::vector<std::uint8_t> f(std::size_t(n) * kFrameBytes);
  for (auto& v : f) v = static_cast<std::uint8_t>(rng() & 0xff);
  return f;
}

// Well-scaled float inputs for gradient checks: raw frames minus the mean reach +-128, and
// float central differences drown in rounding at that scale.
std::vector<float> RandomTensors(int n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<float> d(0.f, 1.f);
  std::vector<float> t(std::size_t(n) * kFrameBytes);
  for (auto& v : t) v = d(rng);
  return t;
}

Matrix RandomMatrix(int r, int c, std::mt19937* rng) {
  std::normal_distribution<float> d(0.f, 1.f);
  Matrix m(r, c);
  for (Eigen::Index i = 0; i < m.size(); ++i) m.data()[i] = d(*rng);
  return m;
}

double Dot(const Matrix& a, const Matrix& b) {
  return (a.cast<double>().array() * b.cast<double>().array()).sum();
}

// Analytic gradients against double-precision central differences (eps 1e-6) of the
// naive reference network; `ref_loss` evaluates the reference with RefParams `P`.
void CheckAgainstReference(const ParamSet& p, testing::RefParams* P,
                           const std::function<double()>& ref_loss, std::size_t begin,
                           std::size_t end, std::mt19937* rng, int per_tensor = 5) {
  int checked = 0;
  for (const TensorInfo& t : p.tensors()) {
    if (t.offset < begin || t.offset >= end) continue;
    for (std::size_t i : SampleIndices(t.offset, t.offset + t.size, per_tensor, rng)) {
      const double keep = P->values[i];
      P->values[i] = keep + 1e-6;
      const double lp = ref_loss();
      P->values[i] = keep - 1e-6;
      const double lm = ref_loss();
      P->values[i] = keep;
      const double num = (lp - lm) / 2e-6, ana = p.grads()[i];
      EXPECT_NEAR(ana, num, 1e-3 + 2e-3 * std::fabs(num)) << t.name << " [" << i - t.offset << "]";
      ++checked;
    }
  }
  EXPECT_GT(checked, 20);
}

struct NetCase {
  Regularization reg;
  Mode mode;
  Activation act = Activation::kElu;
};

class QNetworkGradientTest : public ::testing::TestWithParam<NetCase> {};

TEST_P(QNetworkGradientTest, EveryTensorMatchesCentralDifferences) {
  const NetCase nc = GetParam();
  QNetworkOptions o;
  o.outputs = 5;
  o.trunk.regularization = nc.reg;
  o.trunk.activation = nc.act;
  QNetwork net(o, 21);
  const int n = 2;
  auto inputs = RandomTensors(n, 22);
  std::mt19937 rng(23);
  Matrix r = RandomMatrix(5, n, &rng);
  const FloatBuffer buffers = net.buffers().values();
  auto loss = [&] {
    net.buffers().values() = buffers;  // running-stat updates must not leak
    Rng drop(24);
    return Dot(net.Forward(Observations::Tensors(inputs.data(), n), nc.mode, &drop), r);
  };
  loss();
  net.params().ZeroGrad();
  net.Backward(r);
  const FloatBuffer grads = net.params().grads();
  const bool dropout = nc.reg == Regularization::kDropout ||
                       nc.reg == Regularization::kBatchNormDropout;
  net.buffers().values() = buffers;
  loss();  // dropout masks of the checked forward (reseeded: the same as Backward's)
  std::vector<const FloatBuffer*> masks;
  if (dropout)
    for (int b = 0; b < 3; ++b) masks.push_back(&net.trunk().block(b).dropout_mask());
  testing::RefParams P(net.params(), net.buffers());
  const testing::DVec x(inputs.begin(), inputs.end());
  const bool bn = nc.reg == Regularization::kBatchNorm ||
                  nc.reg == Regularization::kBatchNormDropout;
  const Act act = ToAct(o.trunk.activation);
  auto ref_loss = [&] {
    testing::DVec f = testing::RefTrunk(P, n, bn, nc.mode == Mode::kTrain, act, x, masks);
    testing::DVec h = testing::RefDense(128, 64, n, act, P("fc2/kernel"), P("fc2/bias"), f);
    testing::DVec q = testing::RefDense(64, 5, n, Act::kLinear, P("q/kernel"), P("q/bias"), h);
    double l = 0;
    for (std::size_t i = 0; i < q.size(); ++i) l += q[i] * r.data()[i];
    return l;
  };
  CheckAgainstReference(net.params(), &P, ref_loss, 0, net.params().size(), &rng);
}

INSTANTIATE_TEST_SUITE_P(
    Variants, QNetworkGradientTest,
    ::testing::Values(NetCase{Regularization::kNone, Mode::kTrain},
                      NetCase{Regularization::kDropout, Mode::kTrain},
                      NetCase{Regularization::kBatchNorm, Mode::kTrain},
                      NetCase{Regularization::kBatchNorm, Mode::kInference},
                      NetCase{Regularization::kBatchNormDropout, Mode::kTrain},
                      NetCase{Regularization::kBatchNorm, Mode::kTrain, Activation::kRelu}));

TEST(QNetworkTest, FramesAndTensorsGiveTheSameOutput) {
  QNetwork net(QNetworkOptions{}, 1);
  auto frames = RandomFrames(2, 2);
  std::vector<float> t(2 * kFrameBytes);
  FramesToTensor(frames.data(), 2, t.data());
  Matrix a = net.Forward(Observations::Frames(frames.data(), 2), Mode::kInference, nullptr);
  Matrix b = net.Forward(Observations::Tensors(t.data(), 2), Mode::kInference, nullptr);
  EXPECT_LT((a - b).cwiseAbs().maxCoeff(), 1e-5f * (1 + a.cwiseAbs().maxCoeff()));
  EXPECT_EQ(a.rows(), 7);
}

TEST(QNetworkTest, BatchOfOneMatchesEachColumnInInference) {
  QNetwork net(QNetworkOptions{}, 1);
  auto frames = RandomFrames(4, 3);
  std::vector<float> all(4 * 7), one(7);
  net.Predict(Observations::Frames(frames.data(), 4), all.data());
  for (int i = 0; i < 4; ++i) {
    net.Predict(Observations::Frames(frames.data() + i * kFrameBytes, 1), one.data());
    for (int a = 0; a < 7; ++a)
      EXPECT_NEAR(one[a], all[i * 7 + a], 1e-5 * (1 + std::fabs(all[i * 7 + a])));
  }
}

TEST(QNetworkTest, HasThePapersShapesAndSignature) {
  QNetworkOptions o;
  o.outputs = 7;
  QNetwork net(o, 1);
  EXPECT_EQ(net.signature(), "q_net(outputs=7,act=elu,reg=bn,in=64x64x3)");
  ASSERT_NE(net.params().Find("conv1/kernel"), nullptr);
  EXPECT_EQ(net.params().Find("conv1/kernel")->shape, (std::vector<int>{5, 5, 3, 16}));
  EXPECT_EQ(net.params().Find("fc1/kernel")->shape, (std::vector<int>{256, 128}));
  EXPECT_EQ(net.params().Find("q/kernel")->shape, (std::vector<int>{64, 7}));
  // conv 1216 + 4640 + 18496, BN 2*(16+32+64), FC 32896 + 8256 + 455
  EXPECT_EQ(net.params().size(), 1216u + 4640 + 18496 + 224 + 32896 + 8256 + 455);
  o.outputs = 5;
  EXPECT_NE(QNetwork(o, 1).signature_hash(), net.signature_hash());
  o.outputs = 7;
  o.trunk.activation = Activation::kRelu;
  EXPECT_NE(QNetwork(o, 1).signature(), net.signature());
}

TEST(QNetworkTest, GlorotInitIsWithinLimitsAndSeeded) {
  QNetwork a(QNetworkOptions{}, 5), b(QNetworkOptions{}, 5), c(QNetworkOptions{}, 6);
  EXPECT_EQ(a.params().values(), b.params().values());
  EXPECT_NE(a.params().values(), c.params().values());
  const TensorInfo* k = a.params().Find("conv1/kernel");
  const float limit = std::sqrt(6.f / (75 + 400));
  for (std::size_t i = 0; i < k->size; ++i) EXPECT_LE(std::fabs(a.params().data(k->offset)[i]), limit);
  const TensorInfo* bias = a.params().Find("conv1/bias");
  for (std::size_t i = 0; i < bias->size; ++i) EXPECT_EQ(a.params().data(bias->offset)[i], 0.f);
}

TEST(ActorCriticTest, CriticAndActorGradientsMatchCentralDifferences) {
  ActorCriticOptions o;
  o.output_init_stddev = 0.3f;  // larger than N(0, 0.001) so the heads' gradients are visible
  ActorCritic net(o, 31);
  const int n = 2;
  auto inputs = RandomTensors(n, 32);
  std::mt19937 rng(33);
  Matrix actions = RandomMatrix(3, n, &rng).array().tanh();
  Matrix r = RandomMatrix(1, n, &rng);
  testing::RefParams P(net.params(), net.buffers());
  const testing::DVec x(inputs.begin(), inputs.end());
  auto ref_critic = [&](bool train, const testing::DVec* a_override) {
    testing::DVec f = testing::RefTrunk(P, n, true, train, Act::kElu, x);
    testing::DVec in(std::size_t(n) * 131);
    for (int s = 0; s < n; ++s) {
      for (int i = 0; i < 128; ++i) in[s * 131 + i] = f[s * 128 + i];
      for (int d = 0; d < 3; ++d)
        in[s * 131 + 128 + d] = a_override ? (*a_override)[s * 3 + d] : actions(d, s);
    }
    testing::DVec h = testing::RefDense(131, 64, n, Act::kElu, P("critic_fc/kernel"), P("critic_fc/bias"), in);
    testing::DVec q = testing::RefDense(64, 1, n, Act::kLinear, P("critic_q/kernel"), P("critic_q/bias"), h);
    double l = 0;
    for (int s = 0; s < n; ++s) l += q[s] * r(0, s);
    return std::make_pair(l, f);
  };
  const FloatBuffer buffers = net.buffers().values();
  const Observations obs = Observations::Tensors(inputs.data(), n);

  // Critic: loss = r . Q(s, a), gradient into critic head + trunk (and the actions).
  auto critic_loss = [&] {
    net.buffers().values() = buffers;
    const Matrix& f = net.ForwardTrunk(obs, Mode::kTrain, nullptr);
    return Dot(net.ForwardCritic(f, actions), r);
  };
  critic_loss();
  net.params().ZeroGrad();
  Matrix d_f, d_a;
  net.BackwardCritic(r, true, &d_f, &d_a);
  net.BackwardTrunk(d_f);
  FloatBuffer grads = net.params().grads();
  for (std::size_t i = net.actor_begin(); i < grads.size(); ++i) EXPECT_EQ(grads[i], 0.f);
  CheckAgainstReference(net.params(), &P, [&] { return ref_critic(true, nullptr).first; }, 0,
                        net.actor_begin(), &rng);
  std::vector<float> da(d_a.data(), d_a.data() + d_a.size());
  std::vector<std::size_t> all_a;
  for (Eigen::Index i = 0; i < actions.size(); ++i) all_a.push_back(std::size_t(i));
  auto ra = CheckGradient(actions.data(), all_a, da, critic_loss, 1e-3f);
  EXPECT_EQ(ra.failed, 0) << ra.first_failure;

  // Actor: objective Q(s, mu(s)), gradient into the actor head only (trunk features fixed).
  // Training-mode features (what DdpgLearner uses): normalised, so tanh is not saturated
  // and float 1 - y^2 keeps its precision.
  net.buffers().values() = buffers;
  Matrix features = net.ForwardTrunk(obs, Mode::kTrain, nullptr);
  auto actor_obj = [&] {
    const Matrix mu = net.ForwardActor(features);
    return Dot(net.ForwardCritic(features, mu), r);
  };
  actor_obj();
  net.params().ZeroGrad();
  Matrix d_mu;
  net.BackwardCritic(r, false, nullptr, &d_mu);
  net.BackwardActor(d_mu);
  grads = net.params().grads();
  for (std::size_t i = 0; i < net.actor_begin(); ++i) ASSERT_EQ(grads[i], 0.f) << i;
  net.params().grads() = grads;  // CheckAgainstReference reads p.grads()
  auto ref_actor = [&] {
    testing::DVec f = testing::RefTrunk(P, n, true, true, Act::kElu, x);
    testing::DVec h = testing::RefDense(128, 64, n, Act::kElu, P("actor_fc/kernel"), P("actor_fc/bias"), f);
    testing::DVec mu = testing::RefDense(64, 3, n, Act::kTanh, P("actor_out/kernel"), P("actor_out/bias"), h);
    return ref_critic(true, &mu).first;
  };
  CheckAgainstReference(net.params(), &P, ref_actor, net.actor_begin(), net.params().size(), &rng, 8);

  // learner.actor_trains_trunk: the same objective into the trunk, along both of its paths
  // to Q (the features feed the critic head directly and through the actor head).
  net.buffers().values() = buffers;
  const Matrix& f2 = net.ForwardTrunk(obs, Mode::kTrain, nullptr);
  net.ForwardCritic(f2, net.ForwardActor(f2));
  net.params().ZeroGrad();
  Matrix d_f_critic, d_f_actor;
  net.BackwardCritic(r, false, &d_f_critic, &d_mu);
  net.BackwardActor(d_mu, 0.f, &d_f_actor);
  d_f_critic += d_f_actor;
  net.BackwardTrunk(d_f_critic);
  CheckAgainstReference(net.params(), &P, ref_actor, 0, net.trunk_end(), &rng);
}

TEST(ActorCriticTest, ActionsAreInRangeAndOutputLayersStartNearZero) {
  ActorCritic net(ActorCriticOptions{}, 1);
  auto frames = RandomFrames(4, 2);
  std::vector<float> a(12);
  net.Act(Observations::Frames(frames.data(), 4), a.data());
  for (float v : a) EXPECT_LT(std::fabs(v), 1.f);
  for (const char* name : {"actor_out/kernel", "critic_q/kernel"}) {  // N(0, 0.001)
    const TensorInfo* t = net.params().Find(name);
    ASSERT_NE(t, nullptr);
    double ss = 0;
    for (std::size_t i = 0; i < t->size; ++i) ss += std::pow(net.params().data(t->offset)[i], 2);
    EXPECT_NEAR(std::sqrt(ss / t->size), 1e-3, 3e-4) << name;
  }
  EXPECT_EQ(net.signature(), "actor_critic(actions=3,act=elu,reg=bn,in=64x64x3)");
}

TEST(ActorCriticTest, TwinCriticKeepsTheSingleLayoutAndFoldsIntoIt) {
  ActorCriticOptions o;
  o.output_init_stddev = 0.3f;
  ActorCritic single(o, 5);
  o.twin_critic = true;
  ActorCritic twin(o, 5);
  EXPECT_EQ(twin.signature(), "actor_critic(actions=3,act=elu,reg=bn,in=64x64x3,critic=twin)");
  EXPECT_EQ(twin.critic_heads(), 2);
  // Same seed: every tensor the single network has starts equal (the twin's are drawn last).
  for (const TensorInfo& t : single.params().tensors()) {
    const TensorInfo* u = twin.params().Find(t.name);
    ASSERT_NE(u, nullptr) << t.name;
    EXPECT_TRUE(std::equal(single.params().data(t.offset), single.params().data(t.offset) + t.size,
                           twin.params().data(u->offset)))
        << t.name;
  }
  // The second critic is its own head, inside the critic optimizer's range.
  ASSERT_NE(twin.params().Find("critic2_q/kernel"), nullptr);
  EXPECT_LT(twin.params().Find("critic2_q/bias")->offset, twin.actor_begin());
  const int n = 3;
  auto frames = RandomFrames(n, 6);
  std::mt19937 rng(7);
  Matrix a = RandomMatrix(3, n, &rng).array().tanh();
  const Matrix& f = twin.ForwardTrunk(Observations::Frames(frames.data(), n), Mode::kInference, nullptr);
  const Matrix q0 = twin.ForwardCritic(f, a, 0);
  const Matrix q1 = twin.ForwardCritic(f, a, 1);
  EXPECT_GT((q0 - q1).cwiseAbs().maxCoeff(), 1e-4f);  // two different heads
  // Gradients of head 1 land in head 1 only.
  twin.params().ZeroGrad();
  twin.BackwardCritic(Matrix::Ones(1, n), /*accumulate_params=*/true, nullptr, nullptr, 1);
  for (const TensorInfo& t : twin.params().tensors()) {
    double g = 0;
    for (std::size_t i = 0; i < t.size; ++i) g += std::fabs(twin.params().grad(t.offset)[i]);
    EXPECT_EQ(g > 0, t.name.rfind("critic2_", 0) == 0) << t.name;
  }
  // Folding: the single-critic network then acts and values like the twin's head 0.
  ActorCritic plain(ActorCriticOptions{}, 99);
  twin.FoldTwinInto(&plain);
  std::vector<float> act_twin(n * 3), act_plain(n * 3), q_twin(n), q_plain(n);
  twin.Act(Observations::Frames(frames.data(), n), act_twin.data());
  plain.Act(Observations::Frames(frames.data(), n), act_plain.data());
  EXPECT_EQ(act_twin, act_plain);
  twin.CriticValues(Observations::Frames(frames.data(), n), act_twin.data(), q_twin.data());
  plain.CriticValues(Observations::Frames(frames.data(), n), act_twin.data(), q_plain.data());
  EXPECT_EQ(q_twin, q_plain);
}

}  // namespace
}  // namespace camrl::nn

namespace camrl::nn {
namespace {

TEST(ThreadedTrunkTest, TwoThreadsMatchOneThread) {
  QNetworkOptions one, two;
  two.trunk.threads = 2;
  QNetwork a(one, 41), b(two, 41);
  const int n = 5;  // odd: uneven split
  auto frames = RandomFrames(n, 42);
  std::mt19937 rng(43);
  Matrix r = RandomMatrix(7, n, &rng);
  const Matrix qa = a.Forward(Observations::Frames(frames.data(), n), Mode::kTrain, nullptr);
  const Matrix qb = b.Forward(Observations::Frames(frames.data(), n), Mode::kTrain, nullptr);
  EXPECT_LT((qa - qb).cwiseAbs().maxCoeff(), 1e-4f * (1 + qa.cwiseAbs().maxCoeff()));
  a.params().ZeroGrad();
  b.params().ZeroGrad();
  a.Backward(r);
  b.Backward(r);
  double diff = 0, norm = 0;
  for (std::size_t i = 0; i < a.params().size(); ++i) {
    diff = std::max(diff, double(std::fabs(a.params().grads()[i] - b.params().grads()[i])));
    norm = std::max(norm, double(std::fabs(a.params().grads()[i])));
  }
  EXPECT_LT(diff, 1e-4 * (1 + norm));
  EXPECT_EQ(a.buffers().values().size(), b.buffers().values().size());
}

}  // namespace
}  // namespace camrl::nn
