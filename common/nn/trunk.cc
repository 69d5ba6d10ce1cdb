#include "common/nn/trunk.h"

#include <cmath>
#include <cstring>

#include "common/frame.h"
#include "common/nn/kernels.h"
#include "common/status.h"

namespace camrl::nn {

ConvBlock::ConvBlock(ParamSet* params, ParamSet* buffers, const std::string& name,
                     const ConvGeometry& geometry, const TrunkOptions& options)
    : geometry_(geometry),
      options_(options),
      bn_(options.regularization == Regularization::kBatchNorm ||
          options.regularization == Regularization::kBatchNormDropout),
      dropout_(options.regularization == Regularization::kDropout ||
               options.regularization == Regularization::kBatchNormDropout),
      act_(ToAct(options.activation)),
      copy_input_((geometry.k * geometry.cin) % 16 != 0) {
  const ConvGeometry& g = geometry_;
  w_ = params->Add(name + "/kernel", {g.k, g.k, g.cin, g.cout});
  b_ = params->Add(name + "/bias", {g.cout});
  if (bn_) {
    gamma_ = params->Add(name + "_bn/gamma", {g.cout});
    beta_ = params->Add(name + "_bn/beta", {g.cout});
    rmean_ = buffers->Add(name + "_bn/moving_mean", {g.cout});
    rvar_ = buffers->Add(name + "_bn/moving_variance", {g.cout});
  }
}

void ConvBlock::Init(ParamSet* params, ParamSet* buffers, Rng* rng) const {
  const ConvGeometry& g = geometry_;
  const float fan_in = float(g.k * g.k * g.cin), fan_out = float(g.k * g.k * g.cout);
  const float limit = std::sqrt(6.f / (fan_in + fan_out));
  float* w = params->data(w_);
  for (int i = 0; i < g.cout * g.patch(); ++i) w[i] = rng->Uniform(-limit, limit);
  std::fill(params->data(b_), params->data(b_) + g.cout, 0.f);
  if (bn_) {
    std::fill(params->data(gamma_), params->data(gamma_) + g.cout, 1.f);
    std::fill(params->data(beta_), params->data(beta_) + g.cout, 0.f);
    std::fill(buffers->data(rmean_), buffers->data(rmean_) + g.cout, 0.f);
    std::fill(buffers->data(rvar_), buffers->data(rvar_) + g.cout, 1.f);
  }
}

void ConvBlock::Forward(ParamSet* params, ParamSet* buffers, const float* x,
                        const std::uint8_t* frames, int n, Mode mode, Rng* rng, float* out) {
  const ConvGeometry& g = geometry_;
  const int c = g.cout, oh = g.oh(), ow = g.ow(), opix = oh * ow;
  const int ph = pooled_h(), pw = pooled_w();
  mode_ = mode;
  n_ = n;
  CAMRL_CHECK(x != nullptr || frames != nullptr);
  x_ = x;
  frames_ = frames;
  y_.resize(std::size_t(c) * n * opix);
  const float* w = params->data(w_);
  ConstVectorMap b(params->data(b_), c);
  const kernels::KernelTable& k = kernels::Active();
  const bool batch_stats = bn_ && mode == Mode::kTrain;
  // Batch statistics accumulate while each sample's output is still in cache: per-sample
  // float sums about the bias (a per-channel shift against cancellation), then doubles.
  RunSamples(n, [&](Scratch* sc, int begin, int end) {
    sc->cols.resize(std::size_t(g.patch()) * opix + kSlack);
    MatrixMap cols(sc->cols.data(), g.patch(), opix);
    sc->sum.setZero(c);
    sc->sumsq.setZero(c);
    for (int s = begin; s < end; ++s) {
      SampleIm2Col(s, sc);
      MatrixMap ys(y_.data() + std::size_t(s) * c * opix, c, opix);
      ys.setZero();  // bias added below (or cancelled by BN)
      k.gemm(false, false, c, opix, g.patch(), 1.f, w, c, cols.data(), g.patch(), 1.f, ys.data(), c);
      if (batch_stats) k.channel_sums(ys.data(), c, opix, sc->sum.data(), sc->sumsq.data());
      k.add_bias(ys.data(), c, opix, params->data(b_));
    }
  });
  Eigen::VectorXd sum = Eigen::VectorXd::Zero(c), sumsq = Eigen::VectorXd::Zero(c);
  for (int k = 0; k < workers(); ++k) {  // fixed order: deterministic for a thread count
    sum += scratch_[k].sum;
    sumsq += scratch_[k].sumsq;
  }

  // Per-channel affine z = scale * y + shift that BN (or nothing) applies.
  if (bn_) {
    ConstVectorMap gamma(params->data(gamma_), c), beta(params->data(beta_), c);
    VectorMap rm(buffers->data(rmean_), c), rv(buffers->data(rvar_), c);
    if (mode == Mode::kTrain) {
      const double count = double(n) * opix;
      const Eigen::VectorXd mean_wo_bias = sum / count;
      Vector var = (sumsq / count - mean_wo_bias.cwiseAbs2()).cwiseMax(0.0).cast<float>();
      mean_ = mean_wo_bias.cast<float>() + b;
      inv_std_ = (var.array() + options_.bn_epsilon).rsqrt();
      const float unbias = count > 1 ? float(count / (count - 1)) : 1.f;
      const float mom = options_.bn_momentum;
      rm = mom * rm + (1.f - mom) * mean_;
      rv = mom * rv + (1.f - mom) * unbias * var;
    } else {
      mean_ = rm;
      inv_std_ = (rv.array() + options_.bn_epsilon).rsqrt();
    }
    scale_ = gamma.array() * inv_std_.array();
    shift_ = beta.array() - mean_.array() * scale_.array();
  } else {
    scale_ = Vector::Ones(c);
    shift_ = Vector::Zero(c);
  }

  // Signed pooling on the raw conv output, then the affine map (see trunk.h), per sample.
  const std::size_t pooled = std::size_t(c) * n * ph * pw;
  const std::size_t pooled_per_sample = std::size_t(c) * ph * pw;
  argmax_.resize(pooled);
  a_.resize(pooled);
  const float* yd = y_.data();
  const float* scale = scale_.data();
  const float* shift = shift_.data();
  RunSamples(n, [&](Scratch*, int begin, int end) {
    for (int s = begin; s < end; ++s) {
      const std::size_t first = std::size_t(s) * pooled_per_sample;
      const std::int32_t base = std::int32_t(std::size_t(s) * opix * c);
      k.pool_affine(yd + base, c, ow, ph, pw, base, scale, shift, argmax_.data() + first,
                    a_.data() + first);
      k.activation_forward(int(act_), a_.data() + first, pooled_per_sample);
      std::memcpy(out + first, a_.data() + first, sizeof(float) * pooled_per_sample);
    }
  });
  // The mask is one stream over the whole batch, so it stays on this thread.
  if (dropout_ && mode == Mode::kTrain) {
    CAMRL_CHECK(rng != nullptr);
    DropoutForward(options_.dropout_rate, rng, &mask_, out, pooled);
  }
}

void ConvBlock::SampleIm2Col(int s, Scratch* sc) {
  const ConvGeometry& g = geometry_;
  const std::size_t in_size = std::size_t(g.h) * g.w * g.cin;
  if (frames_ != nullptr && g.k * g.cin <= 16) {  // conv1 on frames: convert inside im2col
    Im2ColFramePadded(g, frames_ + s * kFrameBytes, sc->cols.data());
    return;
  }
  const float* x = x_ + s * in_size;
  if (frames_ != nullptr || copy_input_) {  // into a buffer with Im2ColPadded's slack
    sc->input.resize(in_size + kSlack);
    if (frames_ != nullptr)
      FrameToFloat(frames_ + s * kFrameBytes, 1, sc->input.data());
    else
      std::memcpy(sc->input.data(), x, sizeof(float) * in_size);
    x = sc->input.data();
  }
  Im2ColPadded(g, x, sc->cols.data());
}

void ConvBlock::Backward(ParamSet* params, const float* d_out, float* dx) {
  const ConvGeometry& g = geometry_;
  const int c = g.cout, opix = g.oh() * g.ow();
  const int n = n_;
  const std::size_t pooled = a_.size();
  const std::size_t pooled_per_sample = pooled / std::size_t(n);
  const std::size_t total = std::size_t(c) * n * opix;
  const std::size_t in_size = std::size_t(g.h) * g.w * g.cin;
  const bool batch_stats = bn_ && mode_ == Mode::kTrain;
  const kernels::KernelTable& k = kernels::Active();

  // dz on the pooled elements, through dropout and the activation; with batch norm, each
  // worker also sums dz and dz * xhat over its samples (added below in worker order).
  dz_.resize(pooled);
  const float* yd = y_.data();
  RunSamples(n, [&](Scratch* sc, int begin, int end) {
    const std::size_t first = std::size_t(begin) * pooled_per_sample;
    const std::size_t count = std::size_t(end - begin) * pooled_per_sample;
    float* dz = dz_.data() + first;
    std::memcpy(dz, d_out + first, sizeof(float) * count);
    if (dropout_ && mode_ == Mode::kTrain) {
      for (std::size_t i = 0; i < count; ++i) dz[i] *= mask_[first + i];
    }
    k.activation_backward(int(act_), a_.data() + first, dz, count);
    if (!bn_) return;
    sc->sum_dz.setZero(c);
    sc->sum_dz_xhat.setZero(c);
    for (std::size_t i = 0; i < count; i += c)
      for (int ch = 0; ch < c; ++ch) {
        const float xhat = (yd[argmax_[first + i + ch]] - mean_[ch]) * inv_std_[ch];
        sc->sum_dz[ch] += dz[i + ch];
        sc->sum_dz_xhat[ch] += dz[i + ch] * xhat;
      }
  });

  // dy = slope * y + offset (batch norm's batch-statistic terms, dense), plus the pooled
  // gradient scattered to its argmax.
  Vector slope = Vector::Zero(c), offset = Vector::Zero(c);
  if (bn_) {
    VectorMap dgamma(params->grad(gamma_), c), dbeta(params->grad(beta_), c);
    ConstVectorMap gamma(params->data(gamma_), c);
    Vector sum_dz = scratch_[0].sum_dz, sum_dz_xhat = scratch_[0].sum_dz_xhat;
    for (int k = 1; k < workers(); ++k) {  // fixed order: deterministic for a thread count
      sum_dz += scratch_[k].sum_dz;
      sum_dz_xhat += scratch_[k].sum_dz_xhat;
    }
    dgamma += sum_dz_xhat;
    dbeta += sum_dz;
    if (batch_stats) {
      // dy = inv_std * (dxhat - mean(dxhat) - xhat * mean(dxhat * xhat)), dxhat sparse.
      const float inv_count = 1.f / float(std::size_t(n) * opix);
      Vector m1 = gamma.array() * sum_dz.array() * inv_count;
      Vector m2 = gamma.array() * sum_dz_xhat.array() * inv_count;
      slope = -(inv_std_.array() * inv_std_.array() * m2.array());
      offset = -inv_std_.array() * m1.array() - slope.array() * mean_.array();
    }
  }

  // Conv backward, one sample at a time (im2col recomputed, stays in cache); each worker
  // sums its samples' weight gradients, then the sums are added in worker order.
  dy_.resize(total);
  const float* w = params->data(w_);
  RunSamples(n, [&](Scratch* sc, int begin, int end) {
    sc->cols.resize(std::size_t(g.patch()) * opix + kSlack);
    sc->dcols.resize(std::size_t(g.patch()) * opix);
    sc->dw.setZero(c, g.patch());
    sc->db.setZero(c);
    for (int s = begin; s < end; ++s) {
      float* dys_data = dy_.data() + std::size_t(s) * c * opix;
      MatrixMap dys(dys_data, c, opix);
      if (batch_stats) {
        k.channel_affine(yd + std::size_t(s) * c * opix, c, opix, slope.data(), offset.data(),
                         dys_data);
      } else {
        dys.setZero();
      }
      const std::size_t first = std::size_t(s) * pooled_per_sample;
      for (std::size_t i = first; i < first + pooled_per_sample; i += c)
        for (int ch = 0; ch < c; ++ch) dy_[argmax_[i + ch]] += scale_[ch] * dz_[i + ch];
      SampleIm2Col(s, sc);
      k.gemm(false, true, c, g.patch(), opix, 1.f, dys_data, c, sc->cols.data(), g.patch(), 1.f,
             sc->dw.data(), c);
      k.add_row_sums(dys_data, c, opix, sc->db.data());
      if (dx != nullptr) {
        float* dxs = dx + s * in_size;
        std::fill(dxs, dxs + in_size, 0.f);
        k.gemm(true, false, g.patch(), opix, c, 1.f, w, c, dys_data, c, 0.f, sc->dcols.data(),
               g.patch());
        Col2ImAdd(g, sc->dcols.data(), dxs);
      }
    }
  });
  MatrixMap dw(params->grad(w_), c, g.patch());
  VectorMap db(params->grad(b_), c);
  for (int k = 0; k < workers(); ++k) {
    dw += scratch_[k].dw;
    db += scratch_[k].db;
  }
}

void ConvBlock::RunSamples(int n, const std::function<void(Scratch*, int, int)>& fn) {
  scratch_.resize(workers());
  if (pool_ == nullptr || pool_->size() == 1 || n < 2 * pool_->size()) {  // not worth a hand-off
    for (int k = 1; k < workers(); ++k) {  // their partial sums must read as empty
      scratch_[k].sum.setZero(geometry_.cout);
      scratch_[k].sumsq.setZero(geometry_.cout);
      scratch_[k].dw.setZero(geometry_.cout, geometry_.patch());
      scratch_[k].db.setZero(geometry_.cout);
      scratch_[k].sum_dz.setZero(geometry_.cout);
      scratch_[k].sum_dz_xhat.setZero(geometry_.cout);
    }
    fn(&scratch_[0], 0, n);
    return;
  }
  pool_->ParallelFor(n, [&](int worker, int begin, int end) { fn(&scratch_[worker], begin, end); });
}

// ---------------- Trunk ----------------

Trunk::Trunk(ParamSet* params, ParamSet* buffers, const TrunkOptions& options)
    : options_(options),
      fc_([&]() -> Dense {
        // Blocks register first so parameter order follows the forward pass.
        const ConvGeometry g1{kFrameSide, kFrameSide, kFrameChannels, 5, 2, 16};
        const ConvGeometry g2{15, 15, 16, 3, 1, 32};
        const ConvGeometry g3{6, 6, 32, 3, 1, 64};
        blocks_.emplace_back(params, buffers, "conv1", g1, options);
        blocks_.emplace_back(params, buffers, "conv2", g2, options);
        blocks_.emplace_back(params, buffers, "conv3", g3, options);
        return Dense(params, "fc1", 2 * 2 * 64, kFeatures);
      }()),
      act_(ToAct(options.activation)) {
  if (options.threads > 1) {
    pool_ = ThreadPool::Shared(options.threads);
    for (ConvBlock& b : blocks_) b.set_pool(pool_.get());
    fc_.set_pool(pool_.get());
  }
}

void Trunk::Init(ParamSet* params, ParamSet* buffers, Rng* rng) const {
  for (const ConvBlock& b : blocks_) b.Init(params, buffers, rng);
  fc_.InitGlorot(params, rng);
}

const Matrix& Trunk::Forward(ParamSet* params, ParamSet* buffers, const Observations& obs,
                             Mode mode, Rng* rng) {
  const int n = obs.n;
  CAMRL_CHECK(n > 0 && ((obs.frames != nullptr) != (obs.tensors != nullptr)));
  out1_.resize(blocks_[0].out_size(n));
  out2_.resize(blocks_[1].out_size(n));
  flat_.resize(256, n);
  blocks_[0].Forward(params, buffers, obs.tensors, obs.frames, n, mode, rng, out1_.data());
  blocks_[1].Forward(params, buffers, out1_.data(), nullptr, n, mode, rng, out2_.data());
  blocks_[2].Forward(params, buffers, out2_.data(), nullptr, n, mode, rng, flat_.data());
  fc_.Forward(*params, flat_, &features_);
  ActivationForward(act_, &features_);
  return features_;
}

void Trunk::Backward(ParamSet* params, const Matrix& d_features) {
  d_pre_ = d_features;
  ActivationBackward(act_, features_, &d_pre_);
  fc_.Backward(params, flat_, d_pre_, &d_flat_);
  d2_.resize(out2_.size());
  d1_.resize(out1_.size());
  blocks_[2].Backward(params, d_flat_.data(), d2_.data());
  blocks_[1].Backward(params, d2_.data(), d1_.data());
  blocks_[0].Backward(params, d1_.data(), nullptr);
}

}  // namespace camrl::nn
