// The NN engine's hot kernels behind a table of plain functions, one table per instruction
// set, so that one binary runs the vector code of the CPU it finds.
//
// Design. Each path (x86-64 baseline, AVX2 + FMA, AVX-512 F/BW/DQ/VL + FMA) is
// kernels_impl.h compiled once in its own translation unit with that path's flags
// (kernels_baseline.cc, kernels_avx2.cc, kernels_avx512.cc), with Eigen's namespace renamed
// per unit on the command line (-DEigen=EigenAvx2, ...) and the functions in a namespace
// of the unit's own (camrl::nn::isa_avx2, ...). Without the renaming, the template
// instantiations of the three units (all named Eigen::...) would be merged at link time
// and one arbitrary copy kept for every caller: an AVX-512 copy would then run on a
// baseline CPU. A unit's only external symbol is its table, whose functions take raw
// pointers and scalars, so no Eigen or std:: type crosses between paths. The table is
// picked once (common/cpu/cpu_isa.h: the best path of the CPU, or CAMRL_ISA's); the rest
// of the engine calls the functions below, which forward to it. The kernel units are
// compiled without -march=native in every build (a native build gets the same choice at
// start-up, and the same code as a portable one), which tests/isa_dispatch_test.cc checks
// in the binary's disassembly.
//
// Layout: column-major, as the engine's Matrix (tensor.h); `ld` is the distance between
// columns in floats. Every function requires its pointers to cover the sizes it is given
// and is thread-safe (no state).
#ifndef CAMRL_COMMON_NN_KERNELS_H_
#define CAMRL_COMMON_NN_KERNELS_H_

#include <cstddef>
#include <cstdint>

#include "common/cpu/cpu_isa.h"

namespace camrl::nn::kernels {

// Activation codes of the elementwise kernels (the values of layers.h's Act).
enum ActCode : int { kActElu = 0, kActRelu = 1, kActTanh = 2, kActLinear = 3 };

struct KernelTable {
  const char* isa;  // "baseline", "avx2", "avx512"
  // C[m x n] = alpha * op(A) * op(B) + beta * C, op(A) m x k, op(B) k x n; op(X) is X or
  // X transposed. beta == 0 ignores C's prior contents (NaN included).
  void (*gemm)(bool trans_a, bool trans_b, int m, int n, int k, float alpha, const float* a,
               int lda, const float* b, int ldb, float beta, float* c, int ldc);
  // x[i] = act(x[i]).
  void (*activation_forward)(int act, float* x, std::size_t n);
  // d[i] *= act'(y[i]), from the activation's output y (tanh's 1 - y^2, ELU's
  // min(y, 0) + 1, ReLU's y > 0).
  void (*activation_backward)(int act, const float* y, float* d, std::size_t n);
  // Sum of x[i]^2.
  float (*sum_squares)(const float* x, std::size_t n);
  // One optimizer step on n parameters, gradient g scaled by g_scale first when it is
  // not 0 (clipping; the scaled gradient is written back).
  // RMSprop: s = rho s + (1 - rho) g^2; p -= lr g / (sqrt(s) + eps).
  void (*rmsprop_step)(float* p, float* g, float* s, std::size_t n, float g_scale, float rho,
                       float lr, float eps);
  // Adam: m = b1 m + (1 - b1) g; v = b2 v + (1 - b2) g^2; p -= lr_t m / (sqrt(v) + eps).
  void (*adam_step)(float* p, float* g, float* m, float* v, std::size_t n, float g_scale,
                    float b1, float b2, float lr_t, float eps);

  // out[i] = frame[i] - the common/frame.h mean of i's channel, for one uint8 BGR frame
  // (kFrameBytes values): an observation's float tensor (DCS, CCS's scalar path).
  void (*frame_to_tensor)(const std::uint8_t* frame, float* out);

  // ---- The convolution block's passes (trunk.h), NHWC images, `w` pixels a row. ----
  // im2col of a uint8 BGR frame for a k x k kernel (3 k <= 16) of stride `stride`, the
  // common/frame.h channel mean subtracted: every kernel row is written as 16 floats, the
  // extra ones overwritten by the next or landing in 16 floats of slack past `cols`. The
  // frame must hold 16 bytes from the start of every run.
  void (*frame_cols)(const std::uint8_t* frame, int w, int k, int stride, int oh, int ow,
                     float* cols);
  // im2col of a float image with `cin` channels; kernel rows of 15, 48 or 96 floats are
  // copied rounded up to whole 16-float vectors (reads up to 15 floats past a row, writes
  // up to 16 past `cols`), other lengths exactly.
  void (*image_cols)(const float* x, int w, int cin, int k, int stride, int oh, int ow,
                     float* cols);
  // The transpose of image_cols, added: dx += col2im(dcols) (exact lengths).
  void (*cols_add_image)(const float* dcols, int w, int cin, int k, int stride, int oh, int ow,
                         float* dx);
  // y[:, j] += b for the `cols` columns of y [c x cols].
  void (*add_bias)(float* y, int c, int cols, const float* b);
  // Batch-norm statistics of one sample's y [c x cols]: its column sums and sums of squares
  // in float, then added to sum and sumsq (doubles).
  void (*channel_sums)(const float* y, int c, int cols, double* sum, double* sumsq);
  // out[:, j] = y[:, j] * slope + offset (per channel).
  void (*channel_affine)(const float* y, int c, int cols, const float* slope,
                         const float* offset, float* out);
  // sums[ch] += sum over j of y[ch, j].
  void (*add_row_sums)(const float* y, int c, int cols, float* sums);
  // The signed 2x2 max pool of one sample's conv output y [c x (oh * ow)] (trunk.h): for
  // pooled pixel p of ph x pw, am[p c + ch] = base + the index in y of the channel's
  // maximum of scale[ch] * y (first one on ties), ao[p c + ch] = that value + shift[ch].
  void (*pool_affine)(const float* y, int c, int ow, int ph, int pw, std::int32_t base,
                      const float* scale, const float* shift, std::int32_t* am, float* ao);
};

// The table of this process's path (cpu::ActiveIsa()).
const KernelTable& Active();
// The table of a path, or null when the CPU cannot run it (for tests and benchmarks that
// compare paths in one process).
const KernelTable* ForIsa(cpu::Isa isa);

inline void Gemm(bool trans_a, bool trans_b, int m, int n, int k, float alpha, const float* a,
                 int lda, const float* b, int ldb, float beta, float* c, int ldc) {
  Active().gemm(trans_a, trans_b, m, n, k, alpha, a, lda, b, ldb, beta, c, ldc);
}

}  // namespace camrl::nn::kernels

#endif  // CAMRL_COMMON_NN_KERNELS_H_
