#include "common/env/crop_resize.h"

#include <cmath>

#include "common/cpu/cpu_isa.h"
#include "common/frame.h"
#include "common/nn/kernels.h"
#include "common/status.h"

namespace camrl::env {
namespace {
constexpr int kOne = 2048;  // scalar weights: OpenCV's 11 bits
}  // namespace

CropResizer::CropResizer(int min_half, int max_half) : min_half_(min_half) {
  CAMRL_CHECK(min_half >= 32 && max_half >= min_half);
  for (int half = min_half; half <= max_half; ++half) {
    const int side = 2 * half;
    const double scale = side / 64.0;
    Table t{};
    int off[64];
    double frac[64];
    for (int d = 0; d < 64; ++d) {
      double s = (d + 0.5) * scale - 0.5;
      int i = static_cast<int>(std::floor(s));
      double f = s - i;
      if (i < 0) { i = 0; f = 0; }
      if (i >= side - 1) { i = side - 2; f = 1; }
      off[d] = i;
      frac[d] = f;
      t.xofs[d] = i;
      t.w1x[d] = t.w1y[d] = static_cast<std::int32_t>(std::lround(f * kOne));
      // 6-bit weights for the vector path; a weight of 64/64 moves to the next tap.
      int w6 = static_cast<int>(std::lround(f * 64));
      int row = i;
      if (w6 == 64) { ++row; w6 = 0; }
      t.row[d] = row;
      t.wy[d] = static_cast<std::int16_t>(w6 << 9);
    }
    for (int g = 0; g < 12; ++g) {
      int k0 = 3 * off[(16 * g) / 3] + (16 * g) % 3;
      t.base[g] = k0;
      for (int e = 0; e < 16; ++e) {
        const int j = 16 * g + e, x = j / 3, c = j % 3;
        int k = 3 * off[x] + c;
        int w6 = static_cast<int>(std::lround(frac[x] * 64));
        if (w6 == 64) { k += 3; w6 = 0; }
        CAMRL_CHECK(k - k0 >= 0 && k + 3 - k0 < 128);
        t.idx[g][2 * e] = static_cast<std::uint8_t>(k - k0);
        t.idx[g][2 * e + 1] = static_cast<std::uint8_t>(k + 3 - k0);
        for (int half_reg = 0; half_reg < 2; ++half_reg) {
          t.wx[g][32 * half_reg + 2 * e] = static_cast<std::int8_t>(64 - w6);
          t.wx[g][32 * half_reg + 2 * e + 1] = static_cast<std::int8_t>(w6);
        }
      }
      for (int e = 32; e < 64; ++e) t.idx[g][e] = 0;
    }
    tables_.push_back(t);
  }
}

bool CropResizer::Vectorised() {
  static const bool vbmi = cpu::ActiveIsa() == cpu::Isa::kAvx512 && cpu::CpuHasAvx512Vbmi();
  return vbmi;
}

void CropResizer::RunScalar(const std::uint8_t* src, int stride, int side, std::uint8_t* frame,
                            float* tensor) const {
  const int index = side / 2 - min_half_;
  CAMRL_CHECK(side % 2 == 0 && index >= 0 && index < static_cast<int>(tables_.size()));
  const Table& t = tables_[index];
  // A vertical blend of the two source rows over the window's width (contiguous, so the
  // compiler vectorises it), then the horizontal taps. Weights in 1/128: the vertical sum
  // fits 16 bits, the product 32.
  constexpr int kW = 128;
  const int width = 3 * side;
  alignas(64) std::uint16_t row[3 * 2 * 192 + 8];
  int xo[64];
  std::uint32_t xw1[64], xw0[64];
  for (int x = 0; x < 64; ++x) {
    xo[x] = 3 * t.xofs[x];
    xw1[x] = static_cast<std::uint32_t>((t.w1x[x] * kW + kOne / 2) / kOne);
    xw0[x] = kW - xw1[x];
  }
  for (int y = 0; y < 64; ++y) {
    const std::uint8_t* __restrict r0 = src + static_cast<std::ptrdiff_t>(t.xofs[y]) * stride;
    const std::uint8_t* __restrict r1 = r0 + stride;
    const std::uint16_t wy1 = static_cast<std::uint16_t>((t.w1y[y] * kW + kOne / 2) / kOne);
    const std::uint16_t wy0 = static_cast<std::uint16_t>(kW - wy1);
    for (int i = 0; i < width; ++i) row[i] = static_cast<std::uint16_t>(r0[i] * wy0 + r1[i] * wy1);
    std::uint8_t* out = frame + y * 64 * 3;
    for (int x = 0; x < 64; ++x) {
      const std::uint16_t* a = row + xo[x];
      const std::uint32_t w0 = xw0[x], w1 = xw1[x];
      out[3 * x + 0] = static_cast<std::uint8_t>((a[0] * w0 + a[3] * w1 + (1u << 13)) >> 14);
      out[3 * x + 1] = static_cast<std::uint8_t>((a[1] * w0 + a[4] * w1 + (1u << 13)) >> 14);
      out[3 * x + 2] = static_cast<std::uint8_t>((a[2] * w0 + a[5] * w1 + (1u << 13)) >> 14);
    }
  }
  if (tensor != nullptr) nn::kernels::Active().frame_to_tensor(frame, tensor);
}

void CropResizer::Run(const std::uint8_t* src, int stride, int side, std::uint8_t* frame,
                      float* tensor) const {
  if (!Vectorised()) return RunScalar(src, stride, side, frame, tensor);
  const int index = side / 2 - min_half_;
  CAMRL_CHECK(side % 2 == 0 && index >= 0 && index < static_cast<int>(tables_.size()));
  isa_avx512vbmi::CropResize(tables_[index], src, stride, frame, tensor);
}

}  // namespace camrl::env
