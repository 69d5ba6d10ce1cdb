// The layer primitives, each with forward and backward, in the layout of tensor.h
// ([channels x (sample, y, x)] column-major). The fused production conv block
// (conv_block.h) is built from Im2Col/Col2Im and these rules; the unfused versions here
// are the per-layer references that the gradient checks and the equivalence test use.
#ifndef CAMRL_COMMON_NN_LAYERS_H_
#define CAMRL_COMMON_NN_LAYERS_H_

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "common/nn/network.h"
#include "common/nn/params.h"
#include "common/nn/tensor.h"
#include "common/nn/thread_pool.h"

namespace camrl::nn {

// ---- Dense: y = W x + b; W [out x in] (memory = Keras kernel (in, out) row-major) ----
class Dense {
 public:
  Dense(ParamSet* params, const std::string& name, int in, int out);
  void InitGlorot(ParamSet* params, Rng* rng) const;
  void InitNormal(ParamSet* params, Rng* rng, float stddev) const;
  // x [in x n] -> y [out x n].
  void Forward(const ParamSet& params, const Matrix& x, Matrix* y) const;
  // Accumulates dW, db; writes dx [in x n] unless null.
  void Backward(ParamSet* params, const Matrix& x, const Matrix& dy, Matrix* dx,
                bool accumulate_params = true) const;
  int in() const { return in_; }
  int out() const { return out_; }
  // Splits the products over `pool` (null: the calling thread only): the forward pass and
  // dx by samples, dW and db by output units, so every element is summed as without it.
  // Not owned.
  void set_pool(ThreadPool* pool) { pool_ = pool; }

 private:
  int in_, out_;
  std::size_t w_, b_;
  ThreadPool* pool_ = nullptr;
};

// ---- activations (in place); backward in terms of the OUTPUT y ----
enum class Act { kElu, kRelu, kTanh, kLinear };
Act ToAct(Activation a);
void ActivationForward(Act act, float* x, std::size_t n);
void ActivationForward(Act act, Matrix* x);
// dy *= act'(y).
void ActivationBackward(Act act, const Matrix& y, Matrix* dy);
inline float ActivationScalar(Act act, float x) {
  switch (act) {
    case Act::kElu: return x > 0.f ? x : std::expm1(x);
    case Act::kRelu: return x > 0.f ? x : 0.f;
    case Act::kTanh: return std::tanh(x);
    case Act::kLinear: return x;
  }
  return x;
}
inline float ActivationGradFromOutput(Act act, float y) {
  switch (act) {
    case Act::kElu: return y > 0.f ? 1.f : y + 1.f;
    case Act::kRelu: return y > 0.f ? 1.f : 0.f;
    case Act::kTanh: return 1.f - y * y;
    case Act::kLinear: return 1.f;
  }
  return 1.f;
}

// ---- convolution (valid padding) via im2col ----
struct ConvGeometry {
  int h = 0, w = 0, cin = 0;  // input
  int k = 0, stride = 1;      // square kernel
  int cout = 0;
  int oh() const { return (h - k) / stride + 1; }
  int ow() const { return (w - k) / stride + 1; }
  int patch() const { return k * k * cin; }  // K, rows of the column matrix
};
// One sample: x [cin x h*w] -> cols [patch x oh*ow]; row index (ky, kx, c).
void Im2Col(const ConvGeometry& g, const float* x, float* cols);
// n uint8 frames -> mean-subtracted floats (common/frame.h FramesToTensor, vectorised).
void FrameToFloat(const std::uint8_t* frames, int n, float* out);
// Im2Col that may write 16 floats past the end of cols and read up to 15 floats past a
// kernel row of x (REQUIRES that slack in both buffers); a few vector moves per run.
void Im2ColPadded(const ConvGeometry& g, const float* x, float* cols);
// Im2Col straight from a uint8 frame (cin 3), the common/frame.h mean subtracted, with
// 16-value runs (REQUIRES k * 3 <= 16, and 16 floats of slack in cols);
// reads 16 bytes per kernel row, CHECKed to stay inside the frame.
void Im2ColFramePadded(const ConvGeometry& g, const std::uint8_t* frame, float* cols);
// dx += col2im(dcols) for one sample.
void Col2ImAdd(const ConvGeometry& g, const float* dcols, float* dx);

// Reference conv over a batch: x [cin x n*h*w] -> y [cout x n*oh*ow]; W [cout x patch].
void ConvForward(const ConvGeometry& g, const float* w, const float* b, const float* x, int n,
                 float* y);
// Accumulates dw, db; dx (overwritten) may be null.
void ConvBackward(const ConvGeometry& g, const float* w, const float* x, const float* dy,
                  int n, float* dw, float* db, float* dx);

// ---- max pooling 2x2 stride 2 (floor) ----
// x [c x n*h*w] -> y [c x n*(h/2)*(w/2)]; argmax[i] = index into x of y[i].
void MaxPoolForward(int c, int h, int w, int n, const float* x, float* y,
                    std::vector<std::int32_t>* argmax);
// dx (zeroed first) [c x n*h*w].
void MaxPoolBackward(std::size_t x_size, const std::vector<std::int32_t>& argmax,
                     const float* dy, float* dx);

// ---- batch norm over the rows of x [c x N] ----
struct BatchNormCache {
  Vector mean, inv_std;  // what normalised x (batch stats in kTrain, running in kInference)
  Matrix xhat;
};
// In place. kTrain: batch statistics, and running_* updated with `momentum` (running var
// takes the unbiased batch variance, as Keras/TF's fused batch norm does).
void BatchNormForward(Mode mode, float momentum, float eps, const float* gamma,
                      const float* beta, float* running_mean, float* running_var, Matrix* x,
                      BatchNormCache* cache);
// dy -> dx in place; accumulates dgamma, dbeta.
void BatchNormBackward(Mode mode, const float* gamma, const BatchNormCache& cache, Matrix* d,
                       float* dgamma, float* dbeta);

// ---- dropout: keep with prob 1 - rate, scale kept by 1 / (1 - rate) ----
// mask gets 0 or 1/(1-rate) per element; x *= mask.
void DropoutForward(float rate, Rng* rng, FloatBuffer* mask, float* x, std::size_t n);
void DropoutBackward(const FloatBuffer& mask, float* d, std::size_t n);

}  // namespace camrl::nn

#endif  // CAMRL_COMMON_NN_LAYERS_H_
