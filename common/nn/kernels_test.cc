#include "common/nn/kernels.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <random>
#include <vector>

#include "common/cpu/cpu_isa.h"
#include "common/nn/kernels_check.h"

namespace camrl::nn::kernels {
namespace {

constexpr cpu::Isa kAll[] = {cpu::Isa::kBaseline, cpu::Isa::kAvx2, cpu::Isa::kAvx512};

TEST(Kernels, EveryPathTheCpuRunsMatchesTheDoubleReference) {
  for (cpu::Isa isa : kAll) {
    const KernelTable* t = ForIsa(isa);
    if (t == nullptr) continue;
    EXPECT_STREQ(t->isa, cpu::IsaName(isa));
    EXPECT_EQ(CheckAgainstReference(*t, 7, 150, stderr), 0) << t->isa;
  }
}

TEST(Kernels, EveryPathAgreesWithTheBaselineOnOddShapesAndTransposes) {
  const KernelTable* base = ForIsa(cpu::Isa::kBaseline);
  ASSERT_NE(base, nullptr);
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> u(-1.f, 1.f);
  for (cpu::Isa isa : {cpu::Isa::kAvx2, cpu::Isa::kAvx512}) {
    const KernelTable* t = ForIsa(isa);
    if (t == nullptr) {
      std::printf("this CPU has no %s path; not compared\n", cpu::IsaName(isa));
      continue;
    }
    for (int round = 0; round < 200; ++round) {
      const bool ta = rng() % 2, tb = rng() % 2;
      const int m = 1 + rng() % 97, n = 1 + rng() % 97, k = 1 + rng() % 301;
      const int lda = (ta ? k : m) + rng() % 3, ldb = (tb ? n : k) + rng() % 3, ldc = m + rng() % 3;
      std::vector<float> a(std::size_t(lda) * (ta ? m : k)), b(std::size_t(ldb) * (tb ? k : n));
      std::vector<float> c(std::size_t(ldc) * n);
      for (float& x : a) x = u(rng);
      for (float& x : b) x = u(rng);
      for (float& x : c) x = u(rng);
      std::vector<float> c_base = c;
      const float alpha = round % 3 == 0 ? 1.f : 0.75f, beta = float(round % 2);
      base->gemm(ta, tb, m, n, k, alpha, a.data(), lda, b.data(), ldb, beta, c_base.data(), ldc);
      t->gemm(ta, tb, m, n, k, alpha, a.data(), lda, b.data(), ldb, beta, c.data(), ldc);
      // Float rounding of k products in another order: a few ulps of sqrt(k) * 1.
      const float tol = 1e-6f * float(k) + 1e-6f;
      int bad = 0;
      for (std::size_t i = 0; i < c.size(); ++i)
        if (!(std::fabs(c[i] - c_base[i]) <= tol)) ++bad;
      EXPECT_EQ(bad, 0) << t->isa << " gemm trans " << ta << tb << " m " << m << " n " << n
                        << " k " << k << " lda " << lda << " ldb " << ldb << " ldc " << ldc;
    }
    // Elementwise kernels on a length that is no multiple of any vector width.
    const std::size_t len = 16 * 37 + 5;
    std::vector<float> x(len), y(len), d(len);
    for (std::size_t i = 0; i < len; ++i) x[i] = 8.f * u(rng), d[i] = u(rng);
    for (int act = kActElu; act <= kActLinear; ++act) {
      std::vector<float> xb = x, xt = x, db = d, dt = d;
      base->activation_forward(act, xb.data(), len);
      t->activation_forward(act, xt.data(), len);
      base->activation_backward(act, xb.data(), db.data(), len);
      t->activation_backward(act, xb.data(), dt.data(), len);
      for (std::size_t i = 0; i < len; ++i) {
        ASSERT_NEAR(xt[i], xb[i], 2e-6f * (1.f + std::fabs(xb[i]))) << t->isa << " act " << act << " at " << i;
        ASSERT_NEAR(dt[i], db[i], 1e-6f) << t->isa << " act " << act << " at " << i;
      }
    }
    EXPECT_NEAR(t->sum_squares(x.data(), len), base->sum_squares(x.data(), len),
                1e-5f * base->sum_squares(x.data(), len));
  }
}

TEST(Kernels, PathsTheCpuLacksAreNotOffered) {
  for (cpu::Isa isa : kAll) EXPECT_EQ(ForIsa(isa) != nullptr, cpu::CpuSupports(isa)) << cpu::IsaName(isa);
  EXPECT_TRUE(cpu::CpuSupports(cpu::Isa::kBaseline));
}

TEST(Kernels, ActivePathIsTheBestTheCpuRunsUnlessCamrlIsaNamesOne) {
  const char* forced = std::getenv("CAMRL_ISA");
  cpu::Isa want = cpu::Isa::kBaseline;
  for (cpu::Isa isa : kAll)
    if (forced != nullptr && *forced != '\0' ? std::string(forced) == cpu::IsaName(isa)
                                             : cpu::CpuSupports(isa))
      want = isa;
  EXPECT_STREQ(Active().isa, cpu::IsaName(want));
  EXPECT_EQ(cpu::ActiveIsa(), want);
}

}  // namespace
}  // namespace camrl::nn::kernels
