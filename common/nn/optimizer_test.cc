#include "common/nn/optimizer.h"

#include <gtest/gtest.h>

#include <cmath>

#include "common/nn/losses.h"
#include "common/nn/tensor.h"

namespace camrl::nn {
namespace {

ParamSet TwoParams(float a, float b, float ga, float gb) {
  ParamSet p;
  p.Add("w", {2});
  p.values() = {a, b};
  p.grads() = {ga, gb};
  return p;
}

TEST(OptimizerTest, RmsPropFollowsKerasFormula) {
  ParamSet p = TwoParams(1.f, -2.f, 0.5f, -4.f);
  OptimizerOptions o;  // rmsprop, lr 1e-4, rho 0.9, eps 1e-7
  Optimizer opt(o, 0, 2);
  opt.Step(&p);
  // acc = 0.1 g^2; p -= lr g / (sqrt(acc) + eps)
  const double acc0 = 0.1 * 0.25, acc1 = 0.1 * 16;
  EXPECT_NEAR(p.values()[0], 1.0 - 1e-4 * 0.5 / (std::sqrt(acc0) + 1e-7), 1e-7);
  EXPECT_NEAR(p.values()[1], -2.0 + 1e-4 * 4 / (std::sqrt(acc1) + 1e-7), 1e-7);
  p.grads() = {0.5f, -4.f};
  opt.Step(&p);  // acc = 0.9 acc + 0.1 g^2
  const double acc0b = 0.9 * acc0 + 0.1 * 0.25;
  const double expect0 = 1.0 - 1e-4 * 0.5 / (std::sqrt(acc0) + 1e-7) - 1e-4 * 0.5 / (std::sqrt(acc0b) + 1e-7);
  EXPECT_NEAR(p.values()[0], expect0, 1e-6);
  EXPECT_EQ(opt.step(), 2);
}

TEST(OptimizerTest, AdamFirstStepMovesByLearningRate) {
  ParamSet p = TwoParams(1.f, 1.f, 3.f, -0.01f);
  OptimizerOptions o;
  o.kind = OptimizerKind::kAdam;
  o.learning_rate = 1e-2f;
  Optimizer opt(o, 0, 2);
  opt.Step(&p);
  // Bias-corrected first step: m_hat / sqrt(v_hat) = sign(g).
  EXPECT_NEAR(p.values()[0], 1.f - 1e-2f, 1e-5);
  EXPECT_NEAR(p.values()[1], 1.f + 1e-2f, 1e-4);
}

TEST(OptimizerTest, ClipNormScalesTheGlobalGradient) {
  ParamSet p = TwoParams(0.f, 0.f, 3.f, 4.f);  // norm 5
  OptimizerOptions o;
  o.kind = OptimizerKind::kAdam;  // any kind: clipping happens first
  o.clip_norm = 1.f;
  Optimizer opt(o, 0, 2);
  EXPECT_FLOAT_EQ(opt.Step(&p), 5.f);
  EXPECT_NEAR(p.grads()[0], 0.6f, 1e-6);
  EXPECT_NEAR(p.grads()[1], 0.8f, 1e-6);
}

TEST(OptimizerTest, UpdatesOnlyItsRange) {
  ParamSet p;
  p.Add("a", {2});
  p.Add("b", {2});
  p.values() = {1, 1, 1, 1};
  p.grads() = {1, 1, 1, 1};
  Optimizer opt(OptimizerOptions{}, 2, 4);
  opt.Step(&p);
  EXPECT_EQ(p.values()[0], 1.f);
  EXPECT_EQ(p.values()[1], 1.f);
  EXPECT_LT(p.values()[2], 1.f);
}

TEST(OptimizerTest, SaveLoadContinuesIdentically) {
  ParamSet p = TwoParams(1.f, 2.f, 0.3f, -0.7f);
  OptimizerOptions o;
  o.kind = OptimizerKind::kAdam;
  Optimizer a(o, 0, 2);
  a.Step(&p);
  Optimizer b(o, 0, 2);
  ASSERT_TRUE(b.Load(a.Save()));
  ParamSet pa = p, pb = p;
  a.Step(&pa);
  b.Step(&pb);
  EXPECT_EQ(pa.values(), pb.values());
  OptimizerOptions rms;
  Optimizer c(rms, 0, 2);
  EXPECT_FALSE(c.Load(a.Save()));  // kind mismatch
  Optimizer d(o, 0, 3);
  EXPECT_FALSE(d.Load(a.Save()));  // size mismatch
}

TEST(PolyakTest, MovesTargetByTau) {
  FloatBuffer src = {1.f, 0.f}, dst = {0.f, 1.f};
  PolyakUpdate(src, 0.001f, &dst);
  EXPECT_NEAR(dst[0], 0.001f, 1e-7);
  EXPECT_NEAR(dst[1], 0.999f, 1e-7);
}

TEST(LossTest, HuberIsQuadraticInsideDeltaAndLinearOutside) {
  Matrix pred(1, 2), target(1, 2), grad;
  pred << 0.5f, 3.f;
  target << 0.f, 0.f;
  const float loss = HuberLoss(pred, target, 1.f, &grad);
  EXPECT_NEAR(loss, (0.125f + 2.5f) / 2, 1e-6);  // mean over the 2 samples
  EXPECT_NEAR(grad(0, 0), 0.25f, 1e-6);
  EXPECT_NEAR(grad(0, 1), 0.5f, 1e-6);
}

TEST(LossTest, MseAndItsGradient) {
  Matrix pred(2, 1), target(2, 1), grad;
  pred << 1.f, -1.f;
  target << 0.f, 1.f;
  EXPECT_NEAR(MseLoss(pred, target, &grad), (1.f + 4.f) / 2, 1e-6);
  EXPECT_NEAR(grad(0, 0), 1.f, 1e-6);
  EXPECT_NEAR(grad(1, 0), -2.f, 1e-6);
}

TEST(RngTest, StateRoundTripContinuesTheSequence) {
  Rng a(42);
  a.Next();
  const std::string s = a.State();
  const auto x = a.Next();
  Rng b(0);
  ASSERT_TRUE(b.Restore(s));
  EXPECT_EQ(b.Next(), x);
  EXPECT_FALSE(b.Restore("not a state"));
}

}  // namespace
}  // namespace camrl::nn
