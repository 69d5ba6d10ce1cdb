// Test helper: central-difference gradient checks in float (header-only, tests only).
#ifndef CAMRL_COMMON_NN_GRAD_CHECK_H_
#define CAMRL_COMMON_NN_GRAD_CHECK_H_

#include <cmath>
#include <cstdio>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include "common/nn/tensor.h"

namespace camrl::nn::testing {

struct GradCheckResult {
  int checked = 0;
  int failed = 0;
  double worst = 0;  // largest |num - ana| / (atol + rtol * max(|num|, |ana|))
  std::string first_failure;
};

// Perturbs x[i] for the indices given, comparing d loss / d x[i] from central differences
// with analytic[i]. `loss` must be deterministic (reseed any dropout RNG inside it).
template <typename Analytic>  // any random-access float container
GradCheckResult CheckGradient(float* x, const std::vector<std::size_t>& indices,
                                     const Analytic& analytic,
                                     const std::function<double()>& loss, float eps = 1e-2f,
                                     double atol = 2e-3, double rtol = 2e-2) {
  GradCheckResult r;
  for (std::size_t i : indices) {
    const float keep = x[i];
    x[i] = keep + eps;
    const double lp = loss();
    x[i] = keep - eps;
    const double lm = loss();
    x[i] = keep;
    const double num = (lp - lm) / (2.0 * eps);
    const double ana = analytic[i];
    const double tol = atol + rtol * std::max(std::fabs(num), std::fabs(ana));
    const double err = std::fabs(num - ana) / tol;
    ++r.checked;
    r.worst = std::max(r.worst, err);
    if (err > 1.0) {
      if (r.failed == 0) {
        char buf[160];
        std::snprintf(buf, sizeof buf, "index %zu: numeric %.6g analytic %.6g", i, num, ana);
        r.first_failure = buf;
      }
      ++r.failed;
    }
  }
  return r;
}

// Up to `per` random indices in [begin, end).
inline std::vector<std::size_t> SampleIndices(std::size_t begin, std::size_t end, int per,
                                              std::mt19937* rng) {
  std::vector<std::size_t> out;
  const std::size_t n = end - begin;
  if (n <= static_cast<std::size_t>(per)) {
    for (std::size_t i = begin; i < end; ++i) out.push_back(i);
    return out;
  }
  for (int k = 0; k < per; ++k) out.push_back(begin + (*rng)() % n);
  return out;
}

}  // namespace camrl::nn::testing

#endif  // CAMRL_COMMON_NN_GRAD_CHECK_H_
