// The CCS observation kernel: a square 2z x 2z window of a uint8 BGR frame resized to the
// 64x64 camrl frame with bilinear interpolation (OpenCV's INTER_LINEAR sampling grid:
// source = (d + 0.5) * scale - 0.5), and, fused into the same pass, the mean-subtracted
// float tensor. The sampling positions and weights depend only on the window side, so they
// are computed once per side and the crop origin is a plain pointer offset.
#ifndef CAMRL_COMMON_ENV_CROP_RESIZE_H_
#define CAMRL_COMMON_ENV_CROP_RESIZE_H_

#include <cstdint>
#include <vector>

namespace camrl::env {

// Per-side sampling tables for sides 2 * [min_half, max_half] (even sides only).
class CropResizer {
 public:
  CropResizer(int min_half, int max_half);

  // `src` points at the window's top-left pixel in a frame of `stride` bytes per row;
  // the window is `side` x `side` (side even, 2*min_half <= side <= 2*max_half).
  // Writes kFrameBytes to `frame` and, if `tensor` is not null, kFrameBytes floats.
  void Run(const std::uint8_t* src, int stride, int side, std::uint8_t* frame,
           float* tensor) const;

 private:
  struct Table {
    int offset[64];      // x: byte offset of the left tap (3 * column); y: row index
    std::int32_t w1[64]; // weight of the right/lower tap, in 1/2048
  };
  int min_half_;
  std::vector<Table> tables_;  // index side/2 - min_half
};

}  // namespace camrl::env

#endif  // CAMRL_COMMON_ENV_CROP_RESIZE_H_
