// The kernels of kernels.h, written once on Eigen and compiled once per path: the unit
// that includes this defines CAMRL_KERNELS_NS (its namespace) and CAMRL_KERNELS_ISA (its
// name), and is built with its path's flags and Eigen renamed (see kernels.h). Every
// expression is the one the engine used inline before, so a path gives the results the
// engine compiled for that instruction set gave.
#include <Eigen/Core>
#include <cmath>
#include <cstring>

#if defined(__AVX512F__) || defined(__AVX2__)
#include <immintrin.h>
#endif

#include "common/frame.h"
#include "common/nn/kernels.h"

namespace camrl::nn::CAMRL_KERNELS_NS {
namespace {

using Mat = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic>;
using ConstMap = Eigen::Map<const Mat, Eigen::Unaligned, Eigen::OuterStride<>>;
using MutMap = Eigen::Map<Mat, Eigen::Unaligned, Eigen::OuterStride<>>;
using ArrayMap = Eigen::Map<Eigen::ArrayXf>;
using ConstArrayMap = Eigen::Map<const Eigen::ArrayXf>;

template <class A, class B>
void Product(const A& a, const B& b, float alpha, float beta, MutMap* c) {
  if (beta != 0.f && beta != 1.f) *c *= beta;
  if (alpha == 1.f) {
    if (beta == 0.f)
      c->noalias() = a * b;
    else
      c->noalias() += a * b;
  } else {
    if (beta == 0.f)
      c->noalias() = alpha * a * b;
    else
      c->noalias() += alpha * a * b;
  }
}

void Gemm(bool trans_a, bool trans_b, int m, int n, int k, float alpha, const float* a, int lda,
          const float* b, int ldb, float beta, float* c, int ldc) {
  MutMap cm(c, m, n, Eigen::OuterStride<>(ldc));
  if (m == 0 || n == 0) return;
  if (k == 0) {
    if (beta == 0.f)
      cm.setZero();
    else
      cm *= beta;
    return;
  }
  const ConstMap am(a, trans_a ? k : m, trans_a ? m : k, Eigen::OuterStride<>(lda));
  const ConstMap bm(b, trans_b ? n : k, trans_b ? k : n, Eigen::OuterStride<>(ldb));
  if (!trans_a && !trans_b) return Product(am, bm, alpha, beta, &cm);
  if (!trans_a && trans_b) return Product(am, bm.transpose(), alpha, beta, &cm);
  if (trans_a && !trans_b) return Product(am.transpose(), bm, alpha, beta, &cm);
  Product(am.transpose(), bm.transpose(), alpha, beta, &cm);
}

void ActivationForward(int act, float* x, std::size_t n) {
  ArrayMap a(x, Eigen::Index(n));
  switch (act) {
    // max(x, 0) + expm1(min(x, 0)): no select(), which Eigen 3.4 does not vectorise.
    case kernels::kActElu: a = a.max(0.f) + (a.min(0.f).exp() - 1.f); break;
    case kernels::kActRelu: a = a.max(0.f); break;
    case kernels::kActTanh: a = a.tanh(); break;
    default: break;
  }
}

void ActivationBackward(int act, const float* y, float* dy, std::size_t n) {
  ArrayMap d(dy, Eigen::Index(n));
  ConstArrayMap a(y, Eigen::Index(n));
  switch (act) {
    case kernels::kActElu: d *= a.min(0.f) + 1.f; break;
    case kernels::kActRelu: d = (a > 0.f).select(d, 0.f); break;
    case kernels::kActTanh: d = d * (1.f - a * a); break;
    default: break;
  }
}

float SumSquares(const float* x, std::size_t n) {
  return ConstArrayMap(x, Eigen::Index(n)).square().sum();
}

void RmsPropStep(float* p, float* g, float* s, std::size_t n, float g_scale, float rho, float lr,
                 float eps) {
  const Eigen::Index len = Eigen::Index(n);
  ArrayMap pa(p, len), ga(g, len), sa(s, len);
  if (g_scale > 0.f) ga *= g_scale;
  sa = rho * sa + (1.f - rho) * ga.square();
  pa -= lr * ga / (sa.sqrt() + eps);
}

void AdamStep(float* p, float* g, float* m, float* v, std::size_t n, float g_scale, float b1,
              float b2, float lr_t, float eps) {
  const Eigen::Index len = Eigen::Index(n);
  ArrayMap pa(p, len), ga(g, len), ma(m, len), va(v, len);
  if (g_scale > 0.f) ga *= g_scale;
  ma = b1 * ma + (1.f - b1) * ga;
  va = b2 * va + (1.f - b2) * ga.square();
  pa -= lr_t * ma / (va.sqrt() + eps);
}

void FrameToTensor(const std::uint8_t* frame, float* out) {
  // frame.h's loop, written out here: its inline original, emitted from this unit, would be
  // one more symbol the linker could share with baseline callers.
  for (int p = 0; p < kFramePixels; ++p) {
    out[3 * p + 0] = static_cast<float>(frame[3 * p + 0]) - kChannelMean[0];
    out[3 * p + 1] = static_cast<float>(frame[3 * p + 1]) - kChannelMean[1];
    out[3 * p + 2] = static_cast<float>(frame[3 * p + 2]) - kChannelMean[2];
  }
}

void FrameCols(const std::uint8_t* frame, int w, int k, int stride, int oh, int ow, float* cols) {
  const int run = 3 * k, patch = k * run;
  // Every run starts at a pixel, so the channel pattern B,G,R,B,... is the same for all.
  alignas(64) float mean[16];
  for (int i = 0; i < 16; ++i) mean[i] = kChannelMean[i % 3];
  for (int oy = 0; oy < oh; ++oy)
    for (int ox = 0; ox < ow; ++ox) {
      float* col = cols + (std::size_t(oy) * ow + ox) * patch;
      for (int ky = 0; ky < k; ++ky) {
        const std::uint8_t* src =
            frame + (std::size_t(oy * stride + ky) * w + std::size_t(ox) * stride) * 3;
        float* dst = col + ky * run;
        // GCC leaves the plain loop scalar; 16 bytes -> 16 floats is one vector op chain.
#if defined(__AVX512F__)
        const __m512i v = _mm512_cvtepu8_epi32(_mm_loadu_si128(reinterpret_cast<const __m128i*>(src)));
        _mm512_storeu_ps(dst, _mm512_sub_ps(_mm512_cvtepi32_ps(v), _mm512_load_ps(mean)));
#elif defined(__AVX2__)
        for (int h = 0; h < 16; h += 8) {
          const __m256i v = _mm256_cvtepu8_epi32(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(src + h)));
          _mm256_storeu_ps(dst + h, _mm256_sub_ps(_mm256_cvtepi32_ps(v), _mm256_load_ps(mean + h)));
        }
#else
        for (int i = 0; i < 16; ++i) dst[i] = float(src[i]) - mean[i];
#endif
      }
    }
}

// The paper's three shapes have kernel-row runs of 15, 48 and 96 floats; a compile-time
// length lets the compiler emit a few vector moves instead of a memcpy call per run.
template <int kRun>
void ImageColsPadded(const float* x, int w, int cin, int k, int stride, int oh, int ow,
                     float* cols) {
  constexpr int kCopy = (kRun + 15) / 16 * 16;
  const int patch = k * kRun;
  for (int oy = 0; oy < oh; ++oy)
    for (int ox = 0; ox < ow; ++ox) {
      float* col = cols + (std::size_t(oy) * ow + ox) * patch;
      for (int ky = 0; ky < k; ++ky) {
        const float* src = x + (std::size_t(oy * stride + ky) * w + std::size_t(ox) * stride) * cin;
        std::memcpy(col + ky * kRun, src, sizeof(float) * kCopy);  // constant size: inlined
      }
    }
}

void ImageCols(const float* x, int w, int cin, int k, int stride, int oh, int ow, float* cols) {
  const int run = k * cin, patch = k * run;
  switch (run) {
    case 15: return ImageColsPadded<15>(x, w, cin, k, stride, oh, ow, cols);
    case 48: return ImageColsPadded<48>(x, w, cin, k, stride, oh, ow, cols);
    case 96: return ImageColsPadded<96>(x, w, cin, k, stride, oh, ow, cols);
    default: break;
  }
  for (int oy = 0; oy < oh; ++oy)
    for (int ox = 0; ox < ow; ++ox) {
      float* col = cols + (std::size_t(oy) * ow + ox) * patch;
      for (int ky = 0; ky < k; ++ky) {
        const float* src = x + (std::size_t(oy * stride + ky) * w + std::size_t(ox) * stride) * cin;
        std::memcpy(col + ky * run, src, sizeof(float) * run);
      }
    }
}

void ColsAddImage(const float* dcols, int w, int cin, int k, int stride, int oh, int ow, float* dx) {
  const int run = k * cin, patch = k * run;
  for (int oy = 0; oy < oh; ++oy)
    for (int ox = 0; ox < ow; ++ox) {
      const float* col = dcols + (std::size_t(oy) * ow + ox) * patch;
      for (int ky = 0; ky < k; ++ky) {
        float* dst = dx + (std::size_t(oy * stride + ky) * w + std::size_t(ox) * stride) * cin;
        const float* src = col + ky * run;
        for (int i = 0; i < run; ++i) dst[i] += src[i];
      }
    }
}

using Vec = Eigen::Matrix<float, Eigen::Dynamic, 1>;
using ColMajor = Eigen::Map<Mat>;
using ConstColMajor = Eigen::Map<const Mat>;

void AddBias(float* y, int c, int cols, const float* b) {
  ColMajor(y, c, cols).colwise() += Eigen::Map<const Vec>(b, c);
}

void ChannelSums(const float* y, int c, int cols, double* sum, double* sumsq) {
  // Columns summed into aligned float vectors first (per-sample sums stay exact enough
  // and vectorise across channels), then widened.
  const ConstColMajor ys(y, c, cols);
  Vec s1 = Vec::Zero(c), s2 = Vec::Zero(c);
  for (int j = 0; j < cols; ++j) {
    s1 += ys.col(j);
    s2.array() += ys.col(j).array().square();
  }
  Eigen::Map<Eigen::VectorXd>(sum, c) += s1.cast<double>();
  Eigen::Map<Eigen::VectorXd>(sumsq, c) += s2.cast<double>();
}

void ChannelAffine(const float* y, int c, int cols, const float* slope, const float* offset,
                   float* out) {
  const Eigen::Map<const Vec> sl(slope, c), of(offset, c);
  ColMajor(out, c, cols) = (ConstColMajor(y, c, cols).array().colwise() * sl.array()).colwise() +
                           of.array();
}

void AddRowSums(const float* y, int c, int cols, float* sums) {
  Eigen::Map<Vec>(sums, c) += ConstColMajor(y, c, cols).rowwise().sum();
}

// One 2x2 window across all channels: signed max and its index. Branch-free with restrict
// pointers so the channel loop vectorises; the first maximum wins ties.
inline void PoolChannels(const float* __restrict y0, int c, std::int32_t row, std::int32_t p00,
                         const float* __restrict scale, const float* __restrict shift,
                         std::int32_t* __restrict am, float* __restrict ao) {
  for (int ch = 0; ch < c; ++ch) {
    const float sc = scale[ch];
    const float v0 = sc * y0[ch], v1 = sc * y0[ch + c];
    const float v2 = sc * y0[ch + row], v3 = sc * y0[ch + row + c];
    const bool up1 = v1 > v0, up3 = v3 > v2;
    const float b01 = up1 ? v1 : v0, b23 = up3 ? v3 : v2;
    const std::int32_t o01 = up1 ? c : 0, o23 = up3 ? row + c : row;
    const bool hi = b23 > b01;
    am[ch] = p00 + ch + (hi ? o23 : o01);
    ao[ch] = (hi ? b23 : b01) + shift[ch];
  }
}

void PoolAffine(const float* y, int c, int ow, int ph, int pw, std::int32_t base,
                const float* scale, const float* shift, std::int32_t* am, float* ao) {
  const std::int32_t row = ow * c;
  for (int py = 0; py < ph; ++py)
    for (int px = 0; px < pw; ++px) {
      const std::size_t o = (std::size_t(py) * pw + px) * c;
      const std::int32_t p00 = std::int32_t((std::size_t(2 * py) * ow + 2 * px) * c);
      PoolChannels(y + p00, c, row, base + p00, scale, shift, am + o, ao + o);
    }
}

}  // namespace

extern const kernels::KernelTable kTable;
const kernels::KernelTable kTable = {CAMRL_KERNELS_ISA, Gemm,      ActivationForward,
                                     ActivationBackward, SumSquares, RmsPropStep,
                                     AdamStep,  FrameToTensor,     FrameCols,         ImageCols,
                                     ColsAddImage, AddBias,    ChannelSums,
                                     ChannelAffine, AddRowSums, PoolAffine};

}  // namespace camrl::nn::CAMRL_KERNELS_NS
