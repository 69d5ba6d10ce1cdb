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
  // Two passes: a vertical blend of the two source rows over the window's width (contiguous,
  // so the compiler vectorises it), then the horizontal taps on that row of 16-bit sums.
  // Weights in 1/128 (7 bits): the vertical sum fits 16 bits, the product 32.
  constexpr int kW = 128;
  const int width = 3 * side;
  alignas(64) std::uint16_t row[3 * 2 * 192 + 8];
  int xo[64];
  std::uint32_t xw1[64], xw0[64];
  for (int x = 0; x < 64; ++x) {
    xo[x] = 3 * t.offset[x];
    xw1[x] = static_cast<std::uint32_t>((t.w1[x] * kW + kOne / 2) / kOne);
    xw0[x] = kW - xw1[x];
  }
  for (int y = 0; y < 64; ++y) {
    const std::uint8_t* __restrict r0 = src + static_cast<std::ptrdiff_t>(t.offset[y]) * stride;
    const std::uint8_t* __restrict r1 = r0 + stride;
    const std::uint16_t wy1 = static_cast<std::uint16_t>((t.w1[y] * kW + kOne / 2) / kOne);
    const std::uint16_t wy0 = static_cast<std::uint16_t>(kW - wy1);
    for (int i = 0; i < width; ++i) {
      row[i] = static_cast<std::uint16_t>(r0[i] * wy0 + r1[i] * wy1);
    }
    std::uint8_t* out = frame + y * 64 * 3;
    for (int x = 0; x < 64; ++x) {
      const std::uint16_t* a = row + xo[x];
      const std::uint32_t w0 = xw0[x], w1 = xw1[x];
      out[3 * x + 0] = static_cast<std::uint8_t>((a[0] * w0 + a[3] * w1 + (1u << 13)) >> 14);
      out[3 * x + 1] = static_cast<std::uint8_t>((a[1] * w0 + a[4] * w1 + (1u << 13)) >> 14);
      out[3 * x + 2] = static_cast<std::uint8_t>((a[2] * w0 + a[5] * w1 + (1u << 13)) >> 14);
    }
  }
  if (tensor != nullptr) FrameToTensor(frame, tensor);
}

}  // namespace camrl::env
