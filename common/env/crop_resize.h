// The CCS observation kernel: a square 2z x 2z window of a uint8 BGR frame resized to the
// 64x64 camrl frame with bilinear interpolation (OpenCV's INTER_LINEAR sampling grid:
// source = (d + 0.5) * scale - 0.5), and, fused into the same pass, the mean-subtracted
// float tensor. Sampling positions and weights depend only on the window side, so they are
// computed once per side; the crop origin is a plain pointer offset.
//
// Two implementations give the same frame up to weight rounding (<= 2 levels):
//  - AVX-512 VBMI (crop_resize_vbmi.cc, taken at run time on the AVX-512 path of
//    common/cpu/cpu_isa.h when the CPU has VBMI): per 16 output bytes, two byte permutes gather
//    the taps of both source rows, one maddubs does the horizontal blend, a mulhrs the
//    vertical one; the tensor is written from the same registers.
//  - portable scalar: a vectorisable vertical blend of the two rows, then the taps.
// REQUIRES of the caller: 128 readable bytes past the end of the last source row used (the
// vector path reads ahead); CcsEnv pads its frame for this.
#ifndef CAMRL_COMMON_ENV_CROP_RESIZE_H_
#define CAMRL_COMMON_ENV_CROP_RESIZE_H_

#include <cstdint>
#include <vector>

namespace camrl::env {

constexpr int kCropResizeReadAhead = 128;

class CropResizer {
 public:
  // Tables for even sides 2 * [min_half, max_half] (each >= 64, i.e. a downscale).
  CropResizer(int min_half, int max_half);

  // `src` points at the window's top-left pixel in a frame of `stride` bytes per row; the
  // window is side x side. Writes kFrameBytes to `frame` and, if `tensor` is not null,
  // kFrameBytes floats (frame minus the channel mean).
  void Run(const std::uint8_t* src, int stride, int side, std::uint8_t* frame, float* tensor) const;
  // The portable path, whatever the build (for tests and the benchmark).
  void RunScalar(const std::uint8_t* src, int stride, int side, std::uint8_t* frame,
                 float* tensor) const;
  // True when Run uses the AVX-512 VBMI path.
  static bool Vectorised();

  struct alignas(64) Table {
    // Vector path: output row bytes [16 g, 16 g + 16) of every row come from 128 source
    // bytes starting at base[g]; idx picks (tap0, tap1) byte pairs, w their 1/64 weights.
    std::uint8_t idx[12][64];
    std::int8_t wx[12][64];   // (w0, w1) pairs, repeated in both 256-bit halves
    std::int32_t base[12];
    std::int32_t row[64];     // source row of the upper tap, per output row
    std::int16_t wy[64];      // lower-row weight in 1/64, pre-shifted by 9 for mulhrs
    // Scalar path.
    std::int32_t xofs[64];    // left tap column, per output column
    std::int32_t w1x[64];     // right-tap weight in 1/2048
    std::int32_t w1y[64];     // lower-tap weight in 1/2048
  };

 private:
  int min_half_;
  std::vector<Table> tables_;  // index side/2 - min_half
};

namespace isa_avx512vbmi {
// The vector path of Run for one side's table (crop_resize_vbmi.cc, compiled for AVX-512
// VBMI alone: call it only when CropResizer::Vectorised()).
void CropResize(const CropResizer::Table& t, const std::uint8_t* src, int stride,
                std::uint8_t* frame, float* tensor);
}  // namespace isa_avx512vbmi

}  // namespace camrl::env

#endif  // CAMRL_COMMON_ENV_CROP_RESIZE_H_
