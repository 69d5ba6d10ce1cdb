#include "common/env/crop_resize.h"

#include <cmath>

#include "common/frame.h"
#include "common/status.h"

namespace camrl::env {
namespace {
constexpr int kBits = 11;            // OpenCV's INTER_RESIZE_COEF_BITS
constexpr int kOne = 1 << kBits;     // 2048
constexpr int kShift = 2 * kBits;    // two passes of weights
}  // namespace

CropResizer::CropResizer(int min_half, int max_half) : min_half_(min_half) {
  for (int half = min_half; half <= max_half; ++half) {
    const int side = 2 * half;
    const double scale = side / 64.0;
    Table t;
    for (int d = 0; d < 64; ++d) {
      double s = (d + 0.5) * scale - 0.5;
      int i = static_cast<int>(std::floor(s));
      double f = s - i;
      if (i < 0) { i = 0; f = 0; }
      if (i >= side - 1) { i = side - 2; f = 1; }
      t.offset[d] = i;
      t.w1[d] = static_cast<std::int32_t>(std::lround(f * kOne));
    }
    tables_.push_back(t);
  }
}

void CropResizer::Run(const std::uint8_t* src, int stride, int side, std::uint8_t* frame,
                      float* tensor) const {
  const int index = side / 2 - min_half_;
  CAMRL_CHECK(side % 2 == 0 && index >= 0 && index < static_cast<int>(tables_.size()));
  const Table& t = tables_[index];
  // Horizontal taps and weights, expanded per channel so the inner loop is uniform.
  int xo[64];
  std::int32_t xw1[64], xw0[64];
  for (int x = 0; x < 64; ++x) {
    xo[x] = 3 * t.offset[x];
    xw1[x] = t.w1[x];
    xw0[x] = kOne - t.w1[x];
  }
  constexpr std::int32_t kRound = 1 << (kShift - 1);
  for (int y = 0; y < 64; ++y) {
    const std::uint8_t* r0 = src + static_cast<std::ptrdiff_t>(t.offset[y]) * stride;
    const std::uint8_t* r1 = r0 + stride;
    const std::int32_t wy1 = t.w1[y], wy0 = kOne - wy1;
    std::uint8_t* out = frame + y * 64 * 3;
    for (int x = 0; x < 64; ++x) {
      const std::uint8_t* a = r0 + xo[x];
      const std::uint8_t* b = r1 + xo[x];
      const std::int32_t w0 = xw0[x], w1 = xw1[x];
      for (int c = 0; c < 3; ++c) {
        std::int32_t top = a[c] * w0 + a[c + 3] * w1;
        std::int32_t bot = b[c] * w0 + b[c + 3] * w1;
        out[3 * x + c] = static_cast<std::uint8_t>((top * wy0 + bot * wy1 + kRound) >> kShift);
      }
    }
  }
  if (tensor != nullptr) FrameToTensor(frame, tensor);
}

}  // namespace camrl::env
