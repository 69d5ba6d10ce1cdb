#include "common/nn/kernels_check.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "common/frame.h"

namespace camrl::nn::kernels {
namespace {

int PickSize(std::mt19937& rng) {
  // The engine's odd shapes (75, 15, 129) and vector-width edges, or anything up to 130.
  static const int kEdges[] = {1, 2, 3, 7, 8, 15, 16, 17, 31, 33, 64, 75, 129};
  if (rng() % 2 == 0) return kEdges[rng() % (sizeof kEdges / sizeof kEdges[0])];
  return 1 + int(rng() % 130);
}

std::vector<float> RandomVector(std::mt19937& rng, std::size_t n, float lo, float hi) {
  std::uniform_real_distribution<float> u(lo, hi);
  std::vector<float> v(n);
  for (float& x : v) x = u(rng);
  return v;
}

int CheckGemm(const KernelTable& t, std::mt19937& rng, int rounds, std::FILE* log) {
  static const float kAlphas[] = {1.f, 0.5f, -1.25f};
  static const float kBetas[] = {0.f, 1.f, 0.5f};
  int failures = 0;
  for (int r = 0; r < rounds; ++r) {
    const bool ta = rng() % 2, tb = rng() % 2;
    const int m = PickSize(rng), n = PickSize(rng), k = PickSize(rng);
    const float alpha = kAlphas[rng() % 3], beta = kBetas[rng() % 3];
    const int arows = ta ? k : m, acols = ta ? m : k;
    const int brows = tb ? n : k, bcols = tb ? k : n;
    const int lda = arows + int(rng() % 4), ldb = brows + int(rng() % 4), ldc = m + int(rng() % 4);
    const std::vector<float> a = RandomVector(rng, std::size_t(lda) * acols, -1.f, 1.f);
    const std::vector<float> b = RandomVector(rng, std::size_t(ldb) * bcols, -1.f, 1.f);
    std::vector<float> c = RandomVector(rng, std::size_t(ldc) * n, -1.f, 1.f);
    const std::vector<float> c0 = c;
    // beta == 0 must not read C: poison it.
    if (beta == 0.f)
      for (int j = 0; j < n; ++j)
        for (int i = 0; i < m; ++i) c[std::size_t(j) * ldc + i] = std::numeric_limits<float>::quiet_NaN();
    t.gemm(ta, tb, m, n, k, alpha, a.data(), lda, b.data(), ldb, beta, c.data(), ldc);
    constexpr double kInf = std::numeric_limits<double>::infinity();
    double worst = 0;
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < ldc; ++i) {
        const std::size_t at = std::size_t(j) * ldc + i;
        if (i >= m) {  // rows past m (the leading dimension's padding) stay as they were
          if (c[at] != c0[at]) worst = kInf;
          continue;
        }
        double sum = 0, scale = 0;
        for (int q = 0; q < k; ++q) {
          const double av = ta ? a[std::size_t(i) * lda + q] : a[std::size_t(q) * lda + i];
          const double bv = tb ? b[std::size_t(q) * ldb + j] : b[std::size_t(j) * ldb + q];
          sum += av * bv;
          scale += std::fabs(av * bv);
        }
        const double old = beta == 0.f ? 0.0 : double(c0[at]);
        const double want = alpha * sum + beta * old;
        const double err = std::fabs(double(c[at]) - want) /
                           (std::fabs(alpha) * scale + std::fabs(beta * old) + 1e-6);
        worst = std::max(worst, std::isnan(err) ? kInf : err);
      }
    if (!(worst < 1e-5)) {
      ++failures;
      if (log)
        std::fprintf(log, "%s gemm: trans %d%d m %d n %d k %d lda %d ldb %d ldc %d alpha %g beta %g: "
                     "relative error %g\n", t.isa, ta, tb, m, n, k, lda, ldb, ldc, alpha, beta, worst);
    }
  }
  return failures;
}

double ActForward(int act, double x) {
  switch (act) {
    case kActElu: return x > 0 ? x : std::expm1(x);
    case kActRelu: return x > 0 ? x : 0;
    case kActTanh: return std::tanh(x);
    default: return x;
  }
}

double ActGradFromOutput(int act, double y) {
  switch (act) {
    case kActElu: return y > 0 ? 1 : y + 1;
    case kActRelu: return y > 0 ? 1 : 0;
    case kActTanh: return 1 - y * y;
    default: return 1;
  }
}

// |got - want| within abs + rel * |want| everywhere; else one failure, logged.
int Compare(const KernelTable& t, const char* what, std::size_t n, const std::vector<float>& got,
            const std::vector<double>& want, double abs, double rel, std::FILE* log) {
  for (std::size_t i = 0; i < want.size(); ++i) {
    const double err = std::fabs(double(got[i]) - want[i]);
    if (!(err <= abs + rel * std::fabs(want[i]))) {
      if (log)
        std::fprintf(log, "%s %s: n %zu: element %zu is %.9g, want %.9g\n", t.isa, what, n, i,
                     got[i], want[i]);
      return 1;
    }
  }
  return 0;
}

int CheckElementwise(const KernelTable& t, std::mt19937& rng, int rounds, std::FILE* log) {
  int failures = 0;
  for (int r = 0; r < rounds; ++r) {
    const std::size_t n = std::size_t(PickSize(rng)) * (1 + rng() % 5);
    // Activations, forward and backward.
    for (int act = kActElu; act <= kActLinear; ++act) {
      std::vector<float> x = RandomVector(rng, n, -6.f, 6.f);
      std::vector<double> want(n);
      for (std::size_t i = 0; i < n; ++i) want[i] = ActForward(act, x[i]);
      t.activation_forward(act, x.data(), n);
      failures += Compare(t, "activation_forward", n, x, want, 2e-6, 2e-6, log);
      std::vector<float> d = RandomVector(rng, n, -2.f, 2.f);
      for (std::size_t i = 0; i < n; ++i) want[i] = d[i] * ActGradFromOutput(act, x[i]);
      t.activation_backward(act, x.data(), d.data(), n);
      failures += Compare(t, "activation_backward", n, d, want, 1e-6, 1e-6, log);
    }
    // Sum of squares.
    const std::vector<float> x = RandomVector(rng, n, -3.f, 3.f);
    double ss = 0;
    for (float v : x) ss += double(v) * v;
    failures += Compare(t, "sum_squares", n, {t.sum_squares(x.data(), n)}, {ss}, 0, 1e-5, log);
    // Optimizer steps, with and without gradient scaling.
    const float scale = rng() % 2 ? 0.f : 0.3f;
    const float rho = 0.9f, b1 = 0.9f, b2 = 0.999f, lr = 1e-3f, eps = 1e-7f;
    std::vector<float> p = RandomVector(rng, n, -1.f, 1.f), g = RandomVector(rng, n, -1.f, 1.f);
    std::vector<float> s = RandomVector(rng, n, 0.f, 1.f), v = RandomVector(rng, n, 0.f, 1.f);
    std::vector<double> wp(n), ws(n), wv(n), wg(n);
    for (std::size_t i = 0; i < n; ++i) {
      wg[i] = scale > 0 ? double(g[i]) * scale : g[i];
      ws[i] = rho * double(s[i]) + (1 - rho) * wg[i] * wg[i];
      wp[i] = p[i] - lr * wg[i] / (std::sqrt(ws[i]) + eps);
    }
    {
      std::vector<float> pp = p, gg = g, sg = s;
      t.rmsprop_step(pp.data(), gg.data(), sg.data(), n, scale, rho, lr, eps);
      failures += Compare(t, "rmsprop_step p", n, pp, wp, 1e-6, 1e-5, log);
      failures += Compare(t, "rmsprop_step s", n, sg, ws, 1e-7, 1e-5, log);
      failures += Compare(t, "rmsprop_step g", n, gg, wg, 0, 1e-6, log);
    }
    for (std::size_t i = 0; i < n; ++i) {
      ws[i] = b1 * double(s[i]) + (1 - b1) * wg[i];
      wv[i] = b2 * double(v[i]) + (1 - b2) * wg[i] * wg[i];
      wp[i] = p[i] - lr * ws[i] / (std::sqrt(wv[i]) + eps);
    }
    {
      std::vector<float> pp = p, gg = g, mm = s, vv = v;
      t.adam_step(pp.data(), gg.data(), mm.data(), vv.data(), n, scale, b1, b2, lr, eps);
      failures += Compare(t, "adam_step p", n, pp, wp, 1e-6, 1e-5, log);
      failures += Compare(t, "adam_step m", n, mm, ws, 1e-7, 1e-5, log);
      failures += Compare(t, "adam_step v", n, vv, wv, 1e-7, 1e-5, log);
    }
  }
  return failures;
}

// The conv block's passes on the engine's three shapes plus odd ones, against loops.
int CheckConvPasses(const KernelTable& t, std::mt19937& rng, std::FILE* log) {
  int failures = 0;
  auto fail = [&](const char* what, int a, int b) {
    if (log && failures < 10) std::fprintf(log, "%s %s: case %d, element %d differs\n", t.isa, what, a, b);
    ++failures;
  };
  // frame_to_tensor and frame_cols (conv1: 64 x 64 x 3, k 5, stride 2).
  std::vector<std::uint8_t> frame(kFrameBytes + 16);
  for (auto& v : frame) v = std::uint8_t(rng());
  std::vector<float> tensor(kFrameBytes);
  t.frame_to_tensor(frame.data(), tensor.data());
  for (int i = 0; i < int(kFrameBytes); ++i)
    if (tensor[i] != float(frame[i]) - kChannelMean[i % 3]) { fail("frame_to_tensor", 0, i); break; }
  const int k1 = 5, s1 = 2, o1 = (kFrameSide - k1) / s1 + 1, patch1 = k1 * k1 * 3;
  std::vector<float> cols(std::size_t(patch1) * o1 * o1 + 16);
  t.frame_cols(frame.data(), kFrameSide, k1, s1, o1, o1, cols.data());
  for (int p = 0; p < o1 * o1; ++p)
    for (int e = 0; e < patch1; ++e) {
      const int ky = e / (3 * k1), r = e % (3 * k1);
      const int at = ((p / o1 * s1 + ky) * kFrameSide + p % o1 * s1) * 3 + r;
      if (cols[std::size_t(p) * patch1 + e] != float(frame[at]) - kChannelMean[r % 3]) {
        fail("frame_cols", p, e);
        p = o1 * o1;
        break;
      }
    }
  // image_cols and cols_add_image: runs of 48, 96 (padded copies), 15 and 12 (exact).
  const int shapes[][4] = {{15, 16, 3, 1}, {6, 32, 3, 1}, {9, 5, 3, 2}, {7, 4, 3, 1}};
  for (const auto& sh : shapes) {
    const int w = sh[0], cin = sh[1], k = sh[2], stride = sh[3], o = (w - k) / stride + 1;
    const int patch = k * k * cin;
    std::vector<float> x = RandomVector(rng, std::size_t(w) * w * cin + 16, -1.f, 1.f);
    std::vector<float> c(std::size_t(patch) * o * o + 16);
    t.image_cols(x.data(), w, cin, k, stride, o, o, c.data());
    std::vector<double> dx(std::size_t(w) * w * cin, 0.0);
    for (int p = 0; p < o * o; ++p)
      for (int e = 0; e < patch; ++e) {
        const int ky = e / (k * cin), r = e % (k * cin);
        const int at = ((p / o * stride + ky) * w + p % o * stride) * cin + r;
        if (c[std::size_t(p) * patch + e] != x[at]) fail("image_cols", w, e);
        dx[at] += c[std::size_t(p) * patch + e];
      }
    std::vector<float> got(dx.size(), 0.f);
    t.cols_add_image(c.data(), w, cin, k, stride, o, o, got.data());
    for (std::size_t i = 0; i < dx.size(); ++i)
      if (std::fabs(got[i] - dx[i]) > 1e-5 * (1 + std::fabs(dx[i]))) { fail("cols_add_image", w, int(i)); break; }
  }
  // Per-channel passes on c x cols, c of the engine (16, 32, 64) and an odd one.
  for (int c : {16, 32, 64, 7}) {
    const int ow = 2 * (1 + int(rng() % 6)), oh = 2 * (1 + int(rng() % 6)), n = ow * oh;
    const std::vector<float> y = RandomVector(rng, std::size_t(c) * ow * oh, -2.f, 2.f);
    const std::vector<float> b = RandomVector(rng, c, -1.f, 1.f), sl = RandomVector(rng, c, -1.f, 1.f);
    std::vector<float> yb = y;
    t.add_bias(yb.data(), c, n, b.data());
    std::vector<double> sum(c, 1.0), sumsq(c, 2.0);
    t.channel_sums(y.data(), c, n, sum.data(), sumsq.data());
    std::vector<float> aff(std::size_t(c) * n), rows(c, 0.5f);
    t.channel_affine(y.data(), c, n, sl.data(), b.data(), aff.data());
    t.add_row_sums(y.data(), c, n, rows.data());
    for (int ch = 0; ch < c; ++ch) {
      double s = 0, q = 0;
      for (int j = 0; j < n; ++j) {
        const double v = y[std::size_t(j) * c + ch];
        s += v;
        q += v * v;
        if (std::fabs(yb[std::size_t(j) * c + ch] - (v + b[ch])) > 1e-6) fail("add_bias", c, ch);
        if (std::fabs(aff[std::size_t(j) * c + ch] - (v * sl[ch] + b[ch])) > 1e-5) fail("channel_affine", c, ch);
      }
      if (std::fabs(sum[ch] - 1.0 - s) > 1e-5 * (1 + q) || std::fabs(sumsq[ch] - 2.0 - q) > 1e-5 * (1 + q))
        fail("channel_sums", c, ch);
      if (std::fabs(rows[ch] - 0.5 - s) > 1e-5 * (1 + q)) fail("add_row_sums", c, ch);
    }
    // pool_affine: signed 2x2 max of scale * y, its index, plus shift.
    const int ph = oh / 2, pw = ow / 2;
    std::vector<std::int32_t> am(std::size_t(c) * ph * pw);
    std::vector<float> ao(am.size());
    t.pool_affine(y.data(), c, ow, ph, pw, 1000, sl.data(), b.data(), am.data(), ao.data());
    for (int py = 0; py < ph; ++py)
      for (int px = 0; px < pw; ++px)
        for (int ch = 0; ch < c; ++ch) {
          int best = -1;
          for (int q : {0, 1, 2, 3}) {
            const int at = ((2 * py + q / 2) * ow + 2 * px + q % 2) * c + ch;
            if (best < 0 || sl[ch] * y[at] > sl[ch] * y[best]) best = at;
          }
          const std::size_t o = (std::size_t(py) * pw + px) * c + ch;
          if (am[o] != 1000 + best || ao[o] != sl[ch] * y[best] + b[ch]) fail("pool_affine", c, int(o));
        }
  }
  return failures;
}

}  // namespace

int CheckAgainstReference(const KernelTable& table, unsigned seed, int rounds, std::FILE* log) {
  std::mt19937 rng(seed);
  return CheckGemm(table, rng, rounds, log) + CheckElementwise(table, rng, rounds, log) +
         CheckConvPasses(table, rng, log);
}

}  // namespace camrl::nn::kernels
