// im2col / col2im for the [channels x pixels] (NHWC) layout, and the reference conv.
#include <cstring>

#if defined(__AVX512F__) || defined(__AVX2__)
#include <immintrin.h>
#endif

#include "common/frame.h"
#include "common/nn/layers.h"
#include "common/status.h"

namespace camrl::nn {

namespace {
// The paper's three shapes have kernel-row runs of 15, 48 and 96 floats; a compile-time
// length lets the compiler emit a few vector moves instead of a memcpy call per run.
template <int kRun>
void Im2ColFixed(const ConvGeometry& g, const float* x, float* cols) {
  const int oh = g.oh(), ow = g.ow(), patch = g.patch();
  for (int oy = 0; oy < oh; ++oy)
    for (int ox = 0; ox < ow; ++ox) {
      float* col = cols + (std::size_t(oy) * ow + ox) * patch;
      for (int ky = 0; ky < g.k; ++ky) {
        const float* src =
            x + (std::size_t(oy * g.stride + ky) * g.w + std::size_t(ox) * g.stride) * g.cin;
        float* dst = col + ky * kRun;
        std::memcpy(dst, src, sizeof(float) * kRun);  // constant size: inlined vector moves
      }
    }
}
}  // namespace

void FrameToFloat(const std::uint8_t* frames, int n, float* out) {
  // Channel pattern repeats every 3 values; 48 = lcm(3, 16) keeps the loop vectorised.
  alignas(64) float mean[48];
  for (int i = 0; i < 48; ++i) mean[i] = kChannelMean[i % 3];
  const std::size_t total = std::size_t(n) * kFrameBytes;  // multiple of 48
  for (std::size_t base = 0; base < total; base += 48)
    for (int i = 0; i < 48; ++i) out[base + i] = float(frames[base + i]) - mean[i];
}

// Runs rounded up to whole 16-float vectors: the extra floats land where the next run (or
// the next column) is written right after, and in the 16-float tail slack for the last.
template <int kRun>
void Im2ColPaddedFixed(const ConvGeometry& g, const float* x, float* cols) {
  constexpr int kCopy = (kRun + 15) / 16 * 16;
  const int oh = g.oh(), ow = g.ow(), patch = g.patch();
  for (int oy = 0; oy < oh; ++oy)
    for (int ox = 0; ox < ow; ++ox) {
      float* col = cols + (std::size_t(oy) * ow + ox) * patch;
      for (int ky = 0; ky < g.k; ++ky) {
        const float* src =
            x + (std::size_t(oy * g.stride + ky) * g.w + std::size_t(ox) * g.stride) * g.cin;
        float* dst = col + ky * kRun;
        std::memcpy(dst, src, sizeof(float) * kCopy);  // constant size: inlined vector moves
      }
    }
}

void Im2ColFramePadded(const ConvGeometry& g, const std::uint8_t* frame, float* cols) {
  CAMRL_CHECK(g.cin == kFrameChannels && g.k * g.cin <= 16);
  const int oh = g.oh(), ow = g.ow(), patch = g.patch(), run = g.k * g.cin;
  // The last 16-byte read must stay inside the frame.
  CAMRL_CHECK((std::size_t((oh - 1) * g.stride + g.k - 1) * g.w + std::size_t(ow - 1) * g.stride) *
                      g.cin + 16 <= std::size_t(g.h) * g.w * g.cin);
  // Every run starts at a pixel, so the channel pattern B,G,R,B,... is the same for all.
  alignas(64) float mean[16];
  for (int i = 0; i < 16; ++i) mean[i] = kChannelMean[i % 3];
  for (int oy = 0; oy < oh; ++oy)
    for (int ox = 0; ox < ow; ++ox) {
      float* col = cols + (std::size_t(oy) * ow + ox) * patch;
      for (int ky = 0; ky < g.k; ++ky) {
        const std::uint8_t* src =
            frame + (std::size_t(oy * g.stride + ky) * g.w + std::size_t(ox) * g.stride) * 3;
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

void Im2ColPadded(const ConvGeometry& g, const float* x, float* cols) {
  switch (g.k * g.cin) {
    case 15: return Im2ColPaddedFixed<15>(g, x, cols);
    case 48: return Im2ColPaddedFixed<48>(g, x, cols);
    case 96: return Im2ColPaddedFixed<96>(g, x, cols);
    default: return Im2Col(g, x, cols);
  }
}

void Im2Col(const ConvGeometry& g, const float* x, float* cols) {
  const int run = g.k * g.cin;  // one kernel row is contiguous in NHWC
  switch (run) {
    case 15: return Im2ColFixed<15>(g, x, cols);
    case 48: return Im2ColFixed<48>(g, x, cols);
    case 96: return Im2ColFixed<96>(g, x, cols);
    default: break;
  }
  const int oh = g.oh(), ow = g.ow();
  for (int oy = 0; oy < oh; ++oy)
    for (int ox = 0; ox < ow; ++ox) {
      float* col = cols + (std::size_t(oy) * ow + ox) * g.patch();
      for (int ky = 0; ky < g.k; ++ky) {
        const float* src =
            x + (std::size_t(oy * g.stride + ky) * g.w + std::size_t(ox) * g.stride) * g.cin;
        std::memcpy(col + ky * run, src, sizeof(float) * run);
      }
    }
}

void Col2ImAdd(const ConvGeometry& g, const float* dcols, float* dx) {
  const int oh = g.oh(), ow = g.ow();
  const int run = g.k * g.cin;
  for (int oy = 0; oy < oh; ++oy)
    for (int ox = 0; ox < ow; ++ox) {
      const float* col = dcols + (std::size_t(oy) * ow + ox) * g.patch();
      for (int ky = 0; ky < g.k; ++ky) {
        float* dst =
            dx + (std::size_t(oy * g.stride + ky) * g.w + std::size_t(ox) * g.stride) * g.cin;
        const float* src = col + ky * run;
        for (int i = 0; i < run; ++i) dst[i] += src[i];
      }
    }
}

void ConvForward(const ConvGeometry& g, const float* w, const float* b, const float* x, int n,
                 float* y) {
  const int opix = g.oh() * g.ow();
  Matrix cols(g.patch(), opix);
  ConstMatrixMap wm(w, g.cout, g.patch());
  ConstVectorMap bm(b, g.cout);
  for (int s = 0; s < n; ++s) {
    Im2Col(g, x + std::size_t(s) * g.h * g.w * g.cin, cols.data());
    MatrixMap ym(y + std::size_t(s) * opix * g.cout, g.cout, opix);
    ym.noalias() = wm * cols;
    ym.colwise() += bm;
  }
}

void ConvBackward(const ConvGeometry& g, const float* w, const float* x, const float* dy,
                  int n, float* dw, float* db, float* dx) {
  const int opix = g.oh() * g.ow();
  const std::size_t in_size = std::size_t(g.h) * g.w * g.cin;
  Matrix cols(g.patch(), opix), dcols(g.patch(), opix);
  ConstMatrixMap wm(w, g.cout, g.patch());
  MatrixMap dwm(dw, g.cout, g.patch());
  VectorMap dbm(db, g.cout);
  if (dx != nullptr) std::fill(dx, dx + in_size * n, 0.f);
  for (int s = 0; s < n; ++s) {
    ConstMatrixMap dym(dy + std::size_t(s) * opix * g.cout, g.cout, opix);
    Im2Col(g, x + s * in_size, cols.data());
    dwm.noalias() += dym * cols.transpose();
    dbm += dym.rowwise().sum();
    if (dx != nullptr) {
      dcols.noalias() = wm.transpose() * dym;
      Col2ImAdd(g, dcols.data(), dx + s * in_size);
    }
  }
}

}  // namespace camrl::nn
