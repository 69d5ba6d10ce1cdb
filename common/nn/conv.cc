// im2col / col2im for the [channels x pixels] (NHWC) layout, and the reference conv.
#include <cstring>

#include "common/frame.h"
#include "common/nn/kernels.h"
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

void Im2ColFramePadded(const ConvGeometry& g, const std::uint8_t* frame, float* cols) {
  CAMRL_CHECK(g.cin == kFrameChannels && g.k * g.cin <= 16);
  const int oh = g.oh(), ow = g.ow();
  // The last 16-byte read must stay inside the frame.
  CAMRL_CHECK((std::size_t((oh - 1) * g.stride + g.k - 1) * g.w + std::size_t(ow - 1) * g.stride) *
                      g.cin + 16 <= std::size_t(g.h) * g.w * g.cin);
  kernels::Active().frame_cols(frame, g.w, g.k, g.stride, oh, ow, cols);
}

void Im2ColPadded(const ConvGeometry& g, const float* x, float* cols) {
  kernels::Active().image_cols(x, g.w, g.cin, g.k, g.stride, g.oh(), g.ow(), cols);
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
  kernels::Active().cols_add_image(dcols, g.w, g.cin, g.k, g.stride, g.oh(), g.ow(), dx);
}

void ConvForward(const ConvGeometry& g, const float* w, const float* b, const float* x, int n,
                 float* y) {
  const int opix = g.oh() * g.ow();
  Matrix cols(g.patch(), opix);
  ConstVectorMap bm(b, g.cout);
  for (int s = 0; s < n; ++s) {
    Im2Col(g, x + std::size_t(s) * g.h * g.w * g.cin, cols.data());
    MatrixMap ym(y + std::size_t(s) * opix * g.cout, g.cout, opix);
    kernels::Gemm(false, false, g.cout, opix, g.patch(), 1.f, w, g.cout, cols.data(), g.patch(),
                  0.f, ym.data(), g.cout);
    ym.colwise() += bm;
  }
}

void ConvBackward(const ConvGeometry& g, const float* w, const float* x, const float* dy,
                  int n, float* dw, float* db, float* dx) {
  const int opix = g.oh() * g.ow();
  const std::size_t in_size = std::size_t(g.h) * g.w * g.cin;
  Matrix cols(g.patch(), opix), dcols(g.patch(), opix);
  VectorMap dbm(db, g.cout);
  if (dx != nullptr) std::fill(dx, dx + in_size * n, 0.f);
  for (int s = 0; s < n; ++s) {
    const float* dys = dy + std::size_t(s) * opix * g.cout;
    ConstMatrixMap dym(dys, g.cout, opix);
    Im2Col(g, x + s * in_size, cols.data());
    kernels::Gemm(false, true, g.cout, g.patch(), opix, 1.f, dys, g.cout, cols.data(), g.patch(),
                  1.f, dw, g.cout);
    dbm += dym.rowwise().sum();
    if (dx != nullptr) {
      kernels::Gemm(true, false, g.patch(), opix, g.cout, 1.f, w, g.cout, dys, g.cout, 0.f,
                    dcols.data(), g.patch());
      Col2ImAdd(g, dcols.data(), dx + s * in_size);
    }
  }
}

}  // namespace camrl::nn
