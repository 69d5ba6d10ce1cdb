// The dueling Q head (QNetworkOptions::dueling): value-level output, gradients against the
// double-precision reference, the fold into a plain head, signatures and checkpoint errors.
#include <gtest/gtest.h>

#include <random>

#include "common/frame.h"
#include "common/nn/learner_state.h"
#include "common/nn/network.h"
#include "common/nn/reference_net.h"

namespace camrl::nn {
namespace {

QNetworkOptions Dueling(int outputs) {
  QNetworkOptions o;
  o.outputs = outputs;
  o.dueling = true;
  return o;
}

std::vector<std::uint8_t> RandomFrames(int n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::vector<std::uint8_t> f(std::size_t(n) * kFrameBytes);
  for (auto& v : f) v = static_cast<std::uint8_t>(rng() & 0xff);
  return f;
}

void Fill(QNetwork* net, const std::string& name, const std::vector<float>& values) {
  const TensorInfo* t = net->params().Find(name);
  ASSERT_NE(t, nullptr) << name;
  ASSERT_EQ(t->size, values.size()) << name;
  std::copy(values.begin(), values.end(), net->params().data(t->offset));
}

TEST(DuelingHead, QIsValuePlusAdvantageMinusMeanAdvantageOnAHandCase) {
  QNetwork net(Dueling(3), 1);
  // Zero kernels: the streams are their biases, whatever the input. A = (1, 2, 6), V = 10:
  // Q = 10 + (1, 2, 6) - 3 = (8, 9, 13).
  Fill(&net, "advantage/kernel", std::vector<float>(64 * 3, 0.f));
  Fill(&net, "advantage/bias", {1.f, 2.f, 6.f});
  Fill(&net, "value/kernel", std::vector<float>(64, 0.f));
  Fill(&net, "value/bias", {10.f});
  auto frames = RandomFrames(2, 4);
  std::vector<float> q(2 * 3);
  net.Predict(Observations::Frames(frames.data(), 2), q.data());
  for (int s = 0; s < 2; ++s) {
    EXPECT_FLOAT_EQ(q[s * 3 + 0], 8.f);
    EXPECT_FLOAT_EQ(q[s * 3 + 1], 9.f);
    EXPECT_FLOAT_EQ(q[s * 3 + 2], 13.f);
  }
  // With the value kernel live, V varies per sample while Q - mean(Q) stays A - mean(A).
  std::vector<float> vk(64, 0.f);
  vk[0] = 1.f;
  vk[5] = -0.5f;
  Fill(&net, "value/kernel", vk);
  net.Predict(Observations::Frames(frames.data(), 2), q.data());
  for (int s = 0; s < 2; ++s) {
    const float mean = (q[s * 3] + q[s * 3 + 1] + q[s * 3 + 2]) / 3.f;
    EXPECT_NEAR(q[s * 3 + 0] - mean, -2.f, 1e-5);
    EXPECT_NEAR(q[s * 3 + 2] - mean, 3.f, 1e-5);
  }
}

TEST(DuelingHead, EveryTensorMatchesReferenceCentralDifferences) {
  QNetwork net(Dueling(5), 31);
  const int n = 2;
  std::mt19937_64 in_rng(32);
  std::normal_distribution<float> unit(0.f, 1.f);
  std::vector<float> inputs(std::size_t(n) * kFrameBytes);
  for (auto& v : inputs) v = unit(in_rng);
  Matrix r(5, n);
  std::mt19937 rng(33);
  for (Eigen::Index i = 0; i < r.size(); ++i) r.data()[i] = unit(rng);
  const FloatBuffer buffers = net.buffers().values();
  net.Forward(Observations::Tensors(inputs.data(), n), Mode::kTrain, nullptr);
  net.buffers().values() = buffers;
  net.params().ZeroGrad();
  net.Backward(r);  // d(sum r .* Q)/d params

  testing::RefParams P(net.params(), net.buffers());
  const testing::DVec x(inputs.begin(), inputs.end());
  auto ref_loss = [&] {
    testing::DVec f = testing::RefTrunk(P, n, /*bn=*/true, /*train=*/true, Act::kElu, x);
    testing::DVec h = testing::RefDense(128, 64, n, Act::kElu, P("fc2/kernel"), P("fc2/bias"), f);
    testing::DVec a = testing::RefDense(64, 5, n, Act::kLinear, P("advantage/kernel"),
                                        P("advantage/bias"), h);
    testing::DVec v = testing::RefDense(64, 1, n, Act::kLinear, P("value/kernel"),
                                        P("value/bias"), h);
    double l = 0;
    for (int s = 0; s < n; ++s) {
      double mean = 0;
      for (int k = 0; k < 5; ++k) mean += a[s * 5 + k] / 5;
      for (int k = 0; k < 5; ++k) l += (v[s] + a[s * 5 + k] - mean) * r(k, s);
    }
    return l;
  };
  int checked = 0;
  for (const TensorInfo& t : net.params().tensors()) {
    std::vector<std::size_t> idx;
    for (int k = 0; k < 4; ++k) idx.push_back(t.offset + rng() % t.size);
    for (std::size_t i : idx) {
      const double keep = P.values[i];
      P.values[i] = keep + 1e-6;
      const double lp = ref_loss();
      P.values[i] = keep - 1e-6;
      const double lm = ref_loss();
      P.values[i] = keep;
      const double num = (lp - lm) / 2e-6, ana = net.params().grads()[i];
      EXPECT_NEAR(ana, num, 1e-3 + 2e-3 * std::fabs(num)) << t.name << " [" << i - t.offset << "]";
      ++checked;
    }
  }
  EXPECT_GT(checked, 40);
  // The value stream gets gradient (it would be all-zero if V were disconnected).
  const TensorInfo* vb = net.params().Find("value/bias");
  EXPECT_NE(net.params().grads()[vb->offset], 0.f);
}

TEST(DuelingHead, FoldsIntoAPlainHeadComputingTheSameQ) {
  QNetwork dueling(Dueling(7), 41);
  // Non-trivial BN statistics and biases, so the fold must carry every kind of tensor.
  for (float& v : dueling.buffers().values()) v += 0.25f;
  std::mt19937 rng(42);
  std::normal_distribution<float> unit(0.f, 0.1f);
  for (const char* name : {"advantage/bias", "value/bias", "fc2/bias"}) {
    const TensorInfo* t = dueling.params().Find(name);
    for (std::size_t i = 0; i < t->size; ++i) dueling.params().data(t->offset)[i] = unit(rng);
  }
  QNetworkOptions plain_options = Dueling(7);
  plain_options.dueling = false;
  QNetwork plain(plain_options, 99);
  dueling.FoldDuelingInto(&plain);
  auto frames = RandomFrames(6, 43);
  std::vector<float> qd(6 * 7), qp(6 * 7);
  dueling.Predict(Observations::Frames(frames.data(), 6), qd.data());
  plain.Predict(Observations::Frames(frames.data(), 6), qp.data());
  for (std::size_t i = 0; i < qd.size(); ++i) EXPECT_NEAR(qp[i], qd[i], 1e-5 * (1 + std::fabs(qd[i])));
}

TEST(DuelingHead, SignatureNamesTheHeadAndThePlainSignatureIsUnchanged) {
  QNetworkOptions o;
  o.outputs = 5;
  EXPECT_EQ(QNetwork(o, 1).signature(), "q_net(outputs=5,act=elu,reg=bn,in=64x64x3)");
  QNetwork d(Dueling(5), 1);
  EXPECT_EQ(d.signature(), "q_net(outputs=5,act=elu,reg=bn,in=64x64x3,head=dueling)");
  EXPECT_EQ(d.params().Find("advantage/kernel")->shape, (std::vector<int>{64, 5}));
  EXPECT_EQ(d.params().Find("value/kernel")->shape, (std::vector<int>{64, 1}));
  EXPECT_EQ(d.params().Find("q/kernel"), nullptr);
  // Plain head's parameters + one value unit (64 weights + 1 bias).
  EXPECT_EQ(d.params().size(), QNetwork(o, 1).params().size() + 65);
}

TEST(DuelingHead, WeightsOfOneHeadKindDoNotLoadIntoTheOtherAndTheErrorNamesBoth) {
  QNetworkOptions o;
  o.outputs = 5;
  QNetwork plain(o, 1), dueling(Dueling(5), 1);
  const FloatBuffer before = dueling.params().values();
  Status s = ApplyWeights(CaptureWeights(plain, "online"), &dueling);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("file has a plain head"), std::string::npos) << s.message();
  EXPECT_NE(s.message().find("builds a dueling head"), std::string::npos) << s.message();
  EXPECT_EQ(dueling.params().values(), before);
  s = ApplyWeights(CaptureWeights(dueling, "online"), &plain);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("file has a dueling head"), std::string::npos) << s.message();
  EXPECT_NE(s.message().find("builds a plain head"), std::string::npos) << s.message();
  EXPECT_TRUE(ApplyWeights(CaptureWeights(dueling, "online"), &dueling).ok());
}

}  // namespace
}  // namespace camrl::nn
