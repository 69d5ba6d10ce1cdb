// Per-layer numeric gradient checks, batch-norm modes, and the fused conv block against
// the unfused reference composition.
#include "common/nn/layers.h"

#include <gtest/gtest.h>

#include <random>

#include "common/frame.h"
#include "common/nn/grad_check.h"
#include "common/nn/trunk.h"

namespace camrl::nn {
namespace {

using testing::CheckGradient;
using testing::SampleIndices;

Matrix RandomMatrix(int r, int c, std::mt19937* rng, float scale = 1.f) {
  std::normal_distribution<float> d(0.f, scale);
  Matrix m(r, c);
  for (Eigen::Index i = 0; i < m.size(); ++i) m.data()[i] = d(*rng);
  return m;
}

double Dot(const float* a, const Matrix& r) {
  double s = 0;
  for (Eigen::Index i = 0; i < r.size(); ++i) s += double(a[i]) * r.data()[i];
  return s;
}

std::vector<std::size_t> All(std::size_t n) {
  std::vector<std::size_t> v(n);
  for (std::size_t i = 0; i < n; ++i) v[i] = i;
  return v;
}

#define EXPECT_GRAD_OK(res)                                                        \
  do {                                                                             \
    const auto& r_ = (res);                                                        \
    EXPECT_EQ(r_.failed, 0) << r_.first_failure << " (worst " << r_.worst << ")"; \
    EXPECT_GT(r_.checked, 0);                                                      \
  } while (0)

TEST(DenseTest, GradientsMatchCentralDifferences) {
  std::mt19937 rng(1);
  ParamSet p;
  Dense d(&p, "fc", 5, 4);
  Rng init(2);
  d.InitGlorot(&p, &init);
  p.data(0)[p.size() - 1] = 0.3f;  // non-zero bias
  Matrix x = RandomMatrix(5, 3, &rng), r = RandomMatrix(4, 3, &rng), y, dx;
  auto loss = [&] { d.Forward(p, x, &y); return Dot(y.data(), r); };
  p.ZeroGrad();
  d.Forward(p, x, &y);
  d.Backward(&p, x, r, &dx);
  EXPECT_GRAD_OK(CheckGradient(p.values().data(), All(p.size()), p.grads(), loss));
  std::vector<float> dxv(dx.data(), dx.data() + dx.size());
  EXPECT_GRAD_OK(CheckGradient(x.data(), All(x.size()), dxv, loss));
}

TEST(ActivationTest, GradientsMatchCentralDifferencesAwayFromKinks) {
  std::mt19937 rng(3);
  for (Act act : {Act::kElu, Act::kRelu, Act::kTanh}) {
    Matrix x = RandomMatrix(6, 4, &rng);
    for (Eigen::Index i = 0; i < x.size(); ++i)
      if (std::fabs(x.data()[i]) < 0.05f) x.data()[i] = 0.3f;  // no kink within eps
    Matrix r = RandomMatrix(6, 4, &rng);
    auto loss = [&] { Matrix y = x; ActivationForward(act, &y); return Dot(y.data(), r); };
    Matrix y = x;
    ActivationForward(act, &y);
    Matrix d = r;
    ActivationBackward(act, y, &d);
    std::vector<float> dv(d.data(), d.data() + d.size());
    EXPECT_GRAD_OK(CheckGradient(x.data(), All(x.size()), dv, loss, 1e-3f));
  }
}

TEST(ActivationTest, EluMatchesDefinition) {
  Matrix x(1, 3);
  x << -1.f, 0.f, 2.f;
  ActivationForward(Act::kElu, &x);
  EXPECT_NEAR(x(0, 0), std::exp(-1.f) - 1.f, 1e-6);
  EXPECT_EQ(x(0, 1), 0.f);
  EXPECT_EQ(x(0, 2), 2.f);
}

TEST(ConvTest, ReferenceConvGradientsMatchCentralDifferences) {
  std::mt19937 rng(4);
  const ConvGeometry g{7, 8, 2, 3, 2, 3};  // non-square input, stride 2
  const int n = 2;
  std::vector<float> w(g.cout * g.patch()), b(g.cout);
  Matrix x = RandomMatrix(g.cin, n * g.h * g.w, &rng);
  for (auto& v : w) v = std::normal_distribution<float>(0, 0.5f)(rng);
  for (auto& v : b) v = std::normal_distribution<float>(0, 0.5f)(rng);
  const int out = g.cout * n * g.oh() * g.ow();
  Matrix r = RandomMatrix(out, 1, &rng);
  std::vector<float> y(out);
  auto loss = [&] { ConvForward(g, w.data(), b.data(), x.data(), n, y.data()); return Dot(y.data(), r); };
  std::vector<float> dw(w.size(), 0.f), db(b.size(), 0.f), dx(x.size());
  ConvBackward(g, w.data(), x.data(), r.data(), n, dw.data(), db.data(), dx.data());
  EXPECT_GRAD_OK(CheckGradient(w.data(), All(w.size()), dw, loss));
  EXPECT_GRAD_OK(CheckGradient(b.data(), All(b.size()), db, loss));
  EXPECT_GRAD_OK(CheckGradient(x.data(), All(x.size()), dx, loss));
}

TEST(ConvTest, MatchesDirectConvolutionInNhwcLayout) {
  std::mt19937 rng(5);
  const ConvGeometry g{6, 5, 3, 3, 1, 2};
  Matrix x = RandomMatrix(g.cin, g.h * g.w, &rng);
  std::vector<float> w(g.cout * g.patch()), b = {0.5f, -0.25f}, y(g.cout * g.oh() * g.ow());
  for (auto& v : w) v = std::normal_distribution<float>(0, 1)(rng);
  ConvForward(g, w.data(), b.data(), x.data(), 1, y.data());
  for (int oy = 0; oy < g.oh(); ++oy)
    for (int ox = 0; ox < g.ow(); ++ox)
      for (int o = 0; o < g.cout; ++o) {
        double s = b[o];
        for (int ky = 0; ky < 3; ++ky)
          for (int kx = 0; kx < 3; ++kx)
            for (int c = 0; c < g.cin; ++c)  // Keras kernel (ky, kx, c, o) row-major
              s += w[((ky * 3 + kx) * g.cin + c) * g.cout + o] *
                   x(c, (oy + ky) * g.w + ox + kx);
        EXPECT_NEAR(y[(oy * g.ow() + ox) * g.cout + o], s, 1e-4);
      }
}

TEST(ConvTest, FrameIm2ColEqualsConversionThenIm2Col) {
  std::mt19937 rng(15);
  std::vector<std::uint8_t> frame(kFrameBytes);
  for (auto& v : frame) v = static_cast<std::uint8_t>(rng() & 0xff);
  std::vector<float> ref(kFrameBytes), mine(kFrameBytes);
  FramesToTensor(frame.data(), 1, ref.data());  // common/frame.h
  FrameToFloat(frame.data(), 1, mine.data());
  EXPECT_EQ(ref, mine);
  const ConvGeometry g{64, 64, 3, 5, 2, 16};
  std::vector<float> a(g.patch() * g.oh() * g.ow()), b(a.size() + 16);
  Im2Col(g, ref.data(), a.data());
  Im2ColFramePadded(g, frame.data(), b.data());
  b.resize(a.size());
  EXPECT_EQ(a, b);
  std::vector<float> padded(kFrameBytes + 16), c(a.size() + 16);
  std::copy(ref.begin(), ref.end(), padded.begin());
  Im2ColPadded(g, padded.data(), c.data());
  c.resize(a.size());
  EXPECT_EQ(a, c);
}

TEST(MaxPoolTest, GradientGoesToTheMaximum) {
  std::mt19937 rng(6);
  const int c = 2, h = 5, w = 4, n = 2;  // odd height: last row dropped (floor)
  Matrix x = RandomMatrix(c, n * h * w, &rng);
  std::vector<float> y(c * n * 2 * 2);
  std::vector<std::int32_t> am;
  MaxPoolForward(c, h, w, n, x.data(), y.data(), &am);
  Matrix r = RandomMatrix(int(y.size()), 1, &rng);
  auto loss = [&] {
    std::vector<std::int32_t> a2;
    MaxPoolForward(c, h, w, n, x.data(), y.data(), &a2);
    return Dot(y.data(), r);
  };
  std::vector<float> dx(x.size());
  MaxPoolBackward(x.size(), am, r.data(), dx.data());
  EXPECT_GRAD_OK(CheckGradient(x.data(), All(x.size()), dx, loss, 1e-4f));
  // Row 4 (dropped by floor) receives nothing.
  for (int s = 0; s < n; ++s)
    for (int xx = 0; xx < w; ++xx)
      for (int ch = 0; ch < c; ++ch) EXPECT_EQ(dx[((s * h + 4) * w + xx) * c + ch], 0.f);
}

TEST(BatchNormTest, TrainingGradientsMatchCentralDifferences) {
  std::mt19937 rng(7);
  const int c = 3, N = 10;
  Matrix x = RandomMatrix(c, N, &rng, 2.f), r = RandomMatrix(c, N, &rng);
  std::vector<float> gamma = {1.5f, -0.7f, 0.9f}, beta = {0.1f, 0.2f, -0.3f};
  std::vector<float> rm(c, 0.f), rv(c, 1.f);
  for (Mode mode : {Mode::kTrain, Mode::kInference}) {
    rm = {0.2f, -0.1f, 0.f};
    rv = {1.5f, 0.5f, 2.f};
    auto loss = [&] {
      Matrix y = x;
      std::vector<float> m2 = rm, v2 = rv;  // running stats do not feed the train output
      BatchNormCache cache;
      BatchNormForward(mode, 0.99f, 1e-3f, gamma.data(), beta.data(), m2.data(), v2.data(), &y, &cache);
      return Dot(y.data(), r);
    };
    Matrix y = x, d = r;
    BatchNormCache cache;
    std::vector<float> m2 = rm, v2 = rv;
    BatchNormForward(mode, 0.99f, 1e-3f, gamma.data(), beta.data(), m2.data(), v2.data(), &y, &cache);
    std::vector<float> dg(c, 0.f), dbeta(c, 0.f);
    BatchNormBackward(mode, gamma.data(), cache, &d, dg.data(), dbeta.data());
    std::vector<float> dx(d.data(), d.data() + d.size());
    EXPECT_GRAD_OK(CheckGradient(x.data(), All(x.size()), dx, loss, 1e-3f));
    EXPECT_GRAD_OK(CheckGradient(gamma.data(), All(c), dg, loss, 1e-3f));
    EXPECT_GRAD_OK(CheckGradient(beta.data(), All(c), dbeta, loss, 1e-3f));
  }
}

TEST(BatchNormTest, TrainingUsesBatchStatsAndInferenceUsesRunningStats) {
  std::mt19937 rng(8);
  Matrix x = RandomMatrix(2, 50, &rng, 3.f);
  x.row(0).array() += 5.f;
  std::vector<float> gamma = {1.f, 1.f}, beta = {0.f, 0.f}, rm = {0.f, 0.f}, rv = {1.f, 1.f};
  BatchNormCache cache;
  Matrix y = x;
  BatchNormForward(Mode::kTrain, 0.99f, 1e-3f, gamma.data(), beta.data(), rm.data(), rv.data(), &y, &cache);
  EXPECT_NEAR(y.row(0).mean(), 0.f, 1e-4);  // normalised by the batch
  EXPECT_NEAR((y.row(0).array().square()).mean(), 1.f, 1e-2);
  const float mean0 = x.row(0).mean();
  EXPECT_NEAR(rm[0], 0.01f * mean0, 1e-4);  // running = 0.99 * 0 + 0.01 * batch
  // Inference with fresh running stats (0, 1) is the identity up to eps.
  std::vector<float> rm0 = {0.f, 0.f}, rv0 = {1.f, 1.f};
  Matrix z = x;
  BatchNormForward(Mode::kInference, 0.99f, 1e-3f, gamma.data(), beta.data(), rm0.data(), rv0.data(), &z, &cache);
  EXPECT_NEAR(z(0, 0), x(0, 0) / std::sqrt(1.f + 1e-3f), 1e-4);
  EXPECT_EQ(rm0[0], 0.f);  // inference leaves the statistics alone
  // Many training passes: the running stats converge, so inference ~ training output.
  for (int i = 0; i < 1500; ++i) {
    Matrix t = x;
    BatchNormForward(Mode::kTrain, 0.99f, 1e-3f, gamma.data(), beta.data(), rm.data(), rv.data(), &t, &cache);
  }
  Matrix inf = x;
  BatchNormForward(Mode::kInference, 0.99f, 1e-3f, gamma.data(), beta.data(), rm.data(), rv.data(), &inf, &cache);
  EXPECT_LT((inf - y).cwiseAbs().maxCoeff(), 0.05f);  // differs only by the unbiased variance
}

TEST(DropoutTest, DropsAboutRateAndScalesTheRest) {
  Rng rng(9);
  std::vector<float> x(20000, 1.f);
  FloatBuffer mask;
  DropoutForward(0.2f, &rng, &mask, x.data(), x.size());
  int dropped = 0;
  for (float v : x) {
    if (v == 0.f) ++dropped;
    else EXPECT_FLOAT_EQ(v, 1.25f);
  }
  EXPECT_NEAR(dropped / 20000.0, 0.2, 0.015);
  std::vector<float> d(x.size(), 1.f);
  DropoutBackward(mask, d.data(), d.size());
  for (std::size_t i = 0; i < d.size(); ++i) EXPECT_EQ(d[i], x[i]);
}

// ---- the fused block against the reference composition ----

// Naive double-precision conv -> [BN] -> act -> maxpool of one block, straight from the
// definitions (no im2col, no fusion): the reference for numeric differences at eps 1e-6.
double ReferenceBlockLoss(const ConvGeometry& g, int n, bool bn, Mode mode, Act act,
                          const std::vector<double>& w, const std::vector<double>& b,
                          const std::vector<double>& gamma, const std::vector<double>& beta,
                          const std::vector<float>& rm, const std::vector<float>& rv,
                          const std::vector<double>& x, const Matrix& r) {
  const int oh = g.oh(), ow = g.ow(), c = g.cout;
  std::vector<double> y(std::size_t(n) * oh * ow * c);
  for (int s = 0; s < n; ++s)
    for (int oy = 0; oy < oh; ++oy)
      for (int ox = 0; ox < ow; ++ox)
        for (int o = 0; o < c; ++o) {
          double acc = b[o];
          for (int ky = 0; ky < g.k; ++ky)
            for (int kx = 0; kx < g.k; ++kx)
              for (int ci = 0; ci < g.cin; ++ci)
                acc += w[((ky * g.k + kx) * g.cin + ci) * c + o] *
                       x[((std::size_t(s) * g.h + oy * g.stride + ky) * g.w + ox * g.stride + kx) * g.cin + ci];
          y[((std::size_t(s) * oh + oy) * ow + ox) * c + o] = acc;
        }
  const std::size_t count = std::size_t(n) * oh * ow;
  if (bn)
    for (int o = 0; o < c; ++o) {
      double mean = rm[o], var = rv[o];
      if (mode == Mode::kTrain) {
        mean = 0, var = 0;
        for (std::size_t i = 0; i < count; ++i) mean += y[i * c + o];
        mean /= count;
        for (std::size_t i = 0; i < count; ++i) var += std::pow(y[i * c + o] - mean, 2);
        var /= count;
      }
      for (std::size_t i = 0; i < count; ++i)
        y[i * c + o] = gamma[o] * (y[i * c + o] - mean) / std::sqrt(var + 1e-3) + beta[o];
    }
  for (double& v : y) {
    if (act == Act::kElu) v = v > 0 ? v : std::expm1(v);
    if (act == Act::kRelu) v = v > 0 ? v : 0;
  }
  double loss = 0;
  int k = 0;
  for (int s = 0; s < n; ++s)
    for (int py = 0; py < oh / 2; ++py)
      for (int px = 0; px < ow / 2; ++px)
        for (int o = 0; o < c; ++o) {
          double m = -1e300;
          for (int dy = 0; dy < 2; ++dy)
            for (int dx = 0; dx < 2; ++dx)
              m = std::max(m, y[((std::size_t(s) * oh + 2 * py + dy) * ow + 2 * px + dx) * c + o]);
          loss += m * r.data()[k++];
        }
  return loss;
}

struct BlockCase {
  Regularization reg;
  Activation act;
  Mode mode;
  ConvGeometry g = {9, 9, 3, 3, 1, 4};  // 7x7 conv output -> 3x3 pooled (floor)
};

class FusedBlockTest : public ::testing::TestWithParam<BlockCase> {};

TEST_P(FusedBlockTest, MatchesUnfusedReferenceForwardAndBackward) {
  const BlockCase bc = GetParam();
  std::mt19937 rng(10);
  TrunkOptions opt;
  opt.regularization = bc.reg;
  opt.activation = bc.act;
  const ConvGeometry g = bc.g;
  const int n = 3;
  ParamSet p, buf;
  ConvBlock block(&p, &buf, "c", g, opt);
  Rng init(11);
  block.Init(&p, &buf, &init);
  const bool bn = bc.reg == Regularization::kBatchNorm;
  if (bn) {  // a negative gamma exercises the signed pooling
    float* gamma = p.data(p.Find("c_bn/gamma")->offset);  // cout 4
    gamma[0] = -1.3f; gamma[1] = 0.6f; gamma[2] = 2.f; gamma[3] = 1.f;
    float* beta = p.data(p.Find("c_bn/beta")->offset);
    beta[1] = 0.4f;
    float* rmv = buf.data(buf.Find("c_bn/moving_mean")->offset);
    rmv[2] = 0.3f;
  }
  Matrix x = RandomMatrix(g.cin, n * g.h * g.w, &rng);
  const int pooled = int(block.out_size(n));
  Matrix r = RandomMatrix(pooled, 1, &rng);

  // Reference: conv -> [BN] -> act -> maxpool.
  const float* w = p.data(p.Find("c/kernel")->offset);
  const float* b = p.data(p.Find("c/bias")->offset);
  Matrix y(g.cout, n * g.oh() * g.ow());
  ConvForward(g, w, b, x.data(), n, y.data());
  BatchNormCache cache;
  std::vector<float> rm(4, 0.f), rv(4, 1.f);
  if (bn) {
    rm.assign(buf.data(buf.Find("c_bn/moving_mean")->offset), buf.data(buf.Find("c_bn/moving_mean")->offset) + 4);
    BatchNormForward(bc.mode, 0.99f, 1e-3f, p.data(p.Find("c_bn/gamma")->offset),
                     p.data(p.Find("c_bn/beta")->offset), rm.data(), rv.data(), &y, &cache);
  }
  ActivationForward(ToAct(bc.act), &y);
  std::vector<float> ref(pooled);
  std::vector<std::int32_t> am;
  MaxPoolForward(g.cout, g.oh(), g.ow(), n, y.data(), ref.data(), &am);

  std::vector<float> out(pooled);
  block.Forward(&p, &buf, x.data(), nullptr, n, bc.mode, nullptr, out.data());
  for (int i = 0; i < pooled; ++i) ASSERT_NEAR(out[i], ref[i], 1e-4) << i;

  // Backward of the fused block vs double-precision central differences of the naive
  // reference.
  p.ZeroGrad();
  std::vector<float> dx(x.size());
  block.Backward(&p, r.data(), dx.data());
  auto to_d = [](const float* f, std::size_t n) { return std::vector<double>(f, f + n); };
  const std::size_t patch = std::size_t(g.patch()) * g.cout;
  std::vector<double> wd = to_d(w, patch), bd = to_d(b, g.cout), xd = to_d(x.data(), x.size());
  std::vector<double> gd(g.cout, 1.0), betad(g.cout, 0.0);
  std::vector<float> rmean(g.cout, 0.f), rvar(g.cout, 1.f);
  if (bn) {
    gd = to_d(p.data(p.Find("c_bn/gamma")->offset), g.cout);
    betad = to_d(p.data(p.Find("c_bn/beta")->offset), g.cout);
    const float* m0 = buf.data(buf.Find("c_bn/moving_mean")->offset);
    const float* v0 = buf.data(buf.Find("c_bn/moving_variance")->offset);
    // The block's Forward above updated the running stats in kTrain; kInference used them
    // unchanged, so read them back only for inference.
    rmean.assign(m0, m0 + g.cout);
    rvar.assign(v0, v0 + g.cout);
  }
  auto ref_loss = [&] {
    return ReferenceBlockLoss(g, n, bn, bc.mode, ToAct(bc.act), wd, bd, gd, betad, rmean, rvar, xd, r);
  };
  int failed = 0;
  auto check = [&](std::vector<double>* v, const float* analytic, const char* what) {
    for (std::size_t i = 0; i < v->size(); ++i) {
      const double keep = (*v)[i];
      (*v)[i] = keep + 1e-6;
      const double lp = ref_loss();
      (*v)[i] = keep - 1e-6;
      const double lm = ref_loss();
      (*v)[i] = keep;
      const double num = (lp - lm) / 2e-6;
      if (std::fabs(num - analytic[i]) > 1e-3 + 1e-3 * std::fabs(num)) {
        if (failed++ < 3) ADD_FAILURE() << what << "[" << i << "]: numeric " << num << " analytic " << analytic[i];
      }
    }
  };
  check(&wd, p.grad(p.Find("c/kernel")->offset), "kernel");
  check(&bd, p.grad(p.Find("c/bias")->offset), "bias");
  check(&xd, dx.data(), "x");
  if (bn) {
    check(&gd, p.grad(p.Find("c_bn/gamma")->offset), "gamma");
    check(&betad, p.grad(p.Find("c_bn/beta")->offset), "beta");
  }
  EXPECT_EQ(failed, 0);
}

INSTANTIATE_TEST_SUITE_P(
    Variants, FusedBlockTest,
    ::testing::Values(BlockCase{Regularization::kNone, Activation::kElu, Mode::kTrain},
                      BlockCase{Regularization::kNone, Activation::kRelu, Mode::kTrain},
                      BlockCase{Regularization::kBatchNorm, Activation::kElu, Mode::kTrain},
                      BlockCase{Regularization::kBatchNorm, Activation::kElu, Mode::kInference},
                      BlockCase{Regularization::kBatchNorm, Activation::kRelu, Mode::kTrain},
                      // conv1's kind: 5x5 stride 2 (13x13 -> 5x5 -> 2x2)
                      BlockCase{Regularization::kNone, Activation::kElu, Mode::kTrain,
                                {13, 13, 3, 5, 2, 4}},
                      BlockCase{Regularization::kBatchNorm, Activation::kElu, Mode::kTrain,
                                {13, 13, 3, 5, 2, 4}}));

TEST(FusedBlockDropoutTest, DropoutOnlyInTrainingAndGradientFollowsMask) {
  TrunkOptions opt;
  opt.regularization = Regularization::kDropout;
  const ConvGeometry g{9, 9, 3, 3, 1, 4};
  ParamSet p, buf;
  ConvBlock block(&p, &buf, "c", g, opt);
  Rng init(12);
  block.Init(&p, &buf, &init);
  std::mt19937 rng(13);
  Matrix x = RandomMatrix(3, 2 * 81, &rng);
  const int pooled = int(block.out_size(2));
  std::vector<float> inf(pooled), tr(pooled);
  block.Forward(&p, &buf, x.data(), nullptr, 2, Mode::kInference, nullptr, inf.data());
  Rng drop(14);
  block.Forward(&p, &buf, x.data(), nullptr, 2, Mode::kTrain, &drop, tr.data());
  int zeros = 0;
  for (int i = 0; i < pooled; ++i) {
    if (tr[i] == 0.f && inf[i] != 0.f) ++zeros;
    else EXPECT_NEAR(tr[i], inf[i] * 1.25f, 1e-5);
  }
  EXPECT_GT(zeros, 0);
  Matrix r = RandomMatrix(pooled, 1, &rng);
  p.ZeroGrad();
  std::vector<float> dx(x.size());
  block.Backward(&p, r.data(), dx.data());
  auto loss = [&] {
    Rng d2(14);
    ParamSet b2 = buf;
    std::vector<float> o(pooled);
    ConvBlock blk = block;
    blk.Forward(&p, &b2, x.data(), nullptr, 2, Mode::kTrain, &d2, o.data());
    return Dot(o.data(), r);
  };
  EXPECT_GRAD_OK(CheckGradient(x.data(), All(x.size()), dx, loss, 1e-3f));
}

}  // namespace
}  // namespace camrl::nn
