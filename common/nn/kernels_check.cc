#include "common/nn/kernels_check.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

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

}  // namespace

int CheckAgainstReference(const KernelTable& table, unsigned seed, int rounds, std::FILE* log) {
  std::mt19937 rng(seed);
  return CheckGemm(table, rng, rounds, log) + CheckElementwise(table, rng, rounds, log);
}

}  // namespace camrl::nn::kernels
