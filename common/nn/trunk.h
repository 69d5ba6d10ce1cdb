// The fused conv block and the trunk (conv x3 + FC 128) shared by every network.
//
// ConvBlock fuses conv -> [BN] -> act -> maxpool -> [dropout]. Because BN is a per-channel
// affine map (monotone, direction = sign of gamma) and ELU/ReLU are non-decreasing,
//   maxpool(act(bn(y))) == act(bn(signed_pool(y)))
// where signed_pool takes the max of y where gamma >= 0 and the min where gamma < 0. So
// the block pools the raw conv output first and runs BN-apply and the activation on a
// quarter of the elements; the backward pass uses the same identity (BN's batch-statistic
// terms stay dense, the rest is sparse). The im2col buffer holds ONE sample at a time so
// it stays in L2 cache; the first block reads uint8 frames and subtracts the mean inside
// im2col.
#ifndef CAMRL_COMMON_NN_TRUNK_H_
#define CAMRL_COMMON_NN_TRUNK_H_

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "common/nn/layers.h"
#include "common/nn/network.h"
#include "common/nn/thread_pool.h"

namespace camrl::nn {

class ConvBlock {
 public:
  ConvBlock(ParamSet* params, ParamSet* buffers, const std::string& name,
            const ConvGeometry& geometry, const TrunkOptions& options);
  void Init(ParamSet* params, ParamSet* buffers, Rng* rng) const;

  // Input: float x [cin x n*h*w] or, when frames != null (first block), uint8 frames
  // (converted once per forward, kept for backward).
  // Output: [cout x n*(oh/2)*(ow/2)].
  void Forward(ParamSet* params, ParamSet* buffers, const float* x,
               const std::uint8_t* frames, int n, Mode mode, Rng* rng, float* out);
  // d_out [cout x n*pooled]; accumulates param grads; writes dx unless null.
  void Backward(ParamSet* params, const float* d_out, float* dx);

  int pooled_h() const { return geometry_.oh() / 2; }
  int pooled_w() const { return geometry_.ow() / 2; }
  std::size_t out_size(int n) const {
    return std::size_t(geometry_.cout) * n * pooled_h() * pooled_w();
  }
  const ConvGeometry& geometry() const { return geometry_; }
  // Splits the per-sample loops over `pool` (null: the calling thread only). Not owned.
  void set_pool(ThreadPool* pool) { pool_ = pool; }
  // Dropout mask of the last kTrain forward (0 or 1/(1-rate) per output element).
  const FloatBuffer& dropout_mask() const { return mask_; }

 private:
  ConvGeometry geometry_;
  TrunkOptions options_;
  static constexpr std::size_t kSlack = 16;  // Im2ColPadded's over-read/over-write
  bool bn_, dropout_;
  Act act_;
  // Kernel rows that are not whole 16-float vectors make Im2ColPadded read past a row, so
  // such input (conv1's) is first copied into input_, which has the slack.
  bool copy_input_;
  // Per-worker buffers of the per-sample loops.
  struct Scratch {
    FloatBuffer cols, dcols, input;
    Eigen::VectorXd sum, sumsq;  // batch-norm partial sums (forward)
    Vector sum_dz, sum_dz_xhat;  // batch-norm partial sums (backward)
    Matrix dw;
    Vector db;
  };
  int workers() const { return pool_ != nullptr ? pool_->size() : 1; }
  // fn(scratch, begin, end) over the samples [0, n), split across the pool's workers.
  void RunSamples(int n, const std::function<void(Scratch*, int, int)>& fn);
  // sc->cols = im2col of sample s of the cached input.
  void SampleIm2Col(int s, Scratch* sc);
  ThreadPool* pool_ = nullptr;
  std::vector<Scratch> scratch_;
  std::size_t w_, b_, gamma_ = 0, beta_ = 0, rmean_ = 0, rvar_ = 0;
  // Cache of the last forward.
  Mode mode_ = Mode::kInference;
  int n_ = 0;
  const float* x_ = nullptr;
  const std::uint8_t* frames_ = nullptr;
  FloatBuffer y_;                 // conv output + bias [cout x n*oh*ow]
  std::vector<std::int32_t> argmax_;     // per pooled element: index into y_
  FloatBuffer a_;                 // pooled activations (before dropout)
  FloatBuffer mask_;              // dropout mask
  Vector mean_, inv_std_, scale_, shift_;
  FloatBuffer dz_, dy_;
};

// conv blocks + flatten + FC 128 act. Output features [128 x n].
class Trunk {
 public:
  static constexpr int kFeatures = 128;
  Trunk(ParamSet* params, ParamSet* buffers, const TrunkOptions& options);
  void Init(ParamSet* params, ParamSet* buffers, Rng* rng) const;
  const Matrix& Forward(ParamSet* params, ParamSet* buffers, const Observations& obs,
                        Mode mode, Rng* rng);
  // d_features [128 x n]; accumulates grads of every trunk parameter.
  void Backward(ParamSet* params, const Matrix& d_features);
  const Matrix& features() const { return features_; }
  const ConvBlock& block(int i) const { return blocks_[i]; }

 private:
  TrunkOptions options_;
  std::shared_ptr<ThreadPool> pool_;  // options.threads > 1: ThreadPool::Shared
  std::vector<ConvBlock> blocks_;
  Dense fc_;
  Act act_;
  FloatBuffer out1_, out2_;  // block outputs
  Matrix flat_, features_;          // block 3 output [256 x n], FC output
  FloatBuffer d1_, d2_;
  Matrix d_flat_, d_pre_;
};

}  // namespace camrl::nn

#endif  // CAMRL_COMMON_NN_TRUNK_H_
