#include "common/nn/layers.h"

#include <cmath>
#include <functional>

#include "common/nn/kernels.h"
#include "common/status.h"

namespace camrl::nn {

// ---------------- Dense ----------------

Dense::Dense(ParamSet* params, const std::string& name, int in, int out) : in_(in), out_(out) {
  w_ = params->Add(name + "/kernel", {in, out});
  b_ = params->Add(name + "/bias", {out});
}

void Dense::InitGlorot(ParamSet* params, Rng* rng) const {
  const float limit = std::sqrt(6.f / static_cast<float>(in_ + out_));
  float* w = params->data(w_);
  for (int i = 0; i < in_ * out_; ++i) w[i] = rng->Uniform(-limit, limit);
  std::fill(params->data(b_), params->data(b_) + out_, 0.f);
}

void Dense::InitNormal(ParamSet* params, Rng* rng, float stddev) const {
  float* w = params->data(w_);
  for (int i = 0; i < in_ * out_; ++i) w[i] = rng->Normal(0.f, stddev);
  std::fill(params->data(b_), params->data(b_) + out_, 0.f);
}

namespace {
// A batch's columns (or a layer's rows) are split only when each worker gets this many:
// below it a hand-off costs more than the product.
constexpr int kMinSplit = 8;

// fn(begin, end) over [0, n) split across `pool`'s workers, or all of it on the caller.
void SplitInts(ThreadPool* pool, int n, const std::function<void(int, int)>& fn) {
  if (pool == nullptr || pool->size() == 1 || n < kMinSplit * pool->size()) {
    fn(0, n);
    return;
  }
  pool->ParallelFor(n, [&](int, int begin, int end) { fn(begin, end); });
}
}  // namespace

void Dense::Forward(const ParamSet& params, const Matrix& x, Matrix* y) const {
  CAMRL_CHECK(x.rows() == in_);
  const float* w = params.data(w_);
  ConstVectorMap b(params.data(b_), out_);
  y->resize(out_, x.cols());
  SplitInts(pool_, int(x.cols()), [&](int begin, int end) {
    auto ys = y->middleCols(begin, end - begin);
    kernels::Gemm(false, false, out_, end - begin, in_, 1.f, w, out_,
                  x.data() + std::size_t(begin) * in_, in_, 0.f, ys.data(), out_);
    ys.colwise() += b;
  });
}

void Dense::Backward(ParamSet* params, const Matrix& x, const Matrix& dy, Matrix* dx,
                     bool accumulate_params) const {
  CAMRL_CHECK(dy.rows() == out_ && dy.cols() == x.cols());
  if (accumulate_params) {
    float* dw = params->grad(w_);
    VectorMap db(params->grad(b_), out_);
    SplitInts(pool_, out_, [&](int begin, int end) {
      const int rows = end - begin;
      kernels::Gemm(false, true, rows, in_, int(x.cols()), 1.f, dy.data() + begin, out_, x.data(),
                    in_, 1.f, dw + begin, out_);
      db.segment(begin, rows) += dy.middleRows(begin, rows).rowwise().sum();
    });
  }
  if (dx != nullptr) {
    const float* w = params->data(w_);
    dx->resize(in_, dy.cols());
    SplitInts(pool_, int(dy.cols()), [&](int begin, int end) {
      kernels::Gemm(true, false, in_, end - begin, out_, 1.f, w, out_,
                    dy.data() + std::size_t(begin) * out_, out_, 0.f,
                    dx->data() + std::size_t(begin) * in_, in_);
    });
  }
}

// ---------------- activations ----------------

Act ToAct(Activation a) { return a == Activation::kElu ? Act::kElu : Act::kRelu; }

static_assert(int(Act::kElu) == kernels::kActElu && int(Act::kRelu) == kernels::kActRelu &&
              int(Act::kTanh) == kernels::kActTanh && int(Act::kLinear) == kernels::kActLinear);

void ActivationForward(Act act, float* x, std::size_t n) {
  kernels::Active().activation_forward(int(act), x, n);
}

void ActivationForward(Act act, Matrix* x) {
  ActivationForward(act, x->data(), static_cast<std::size_t>(x->size()));
}

void ActivationBackward(Act act, const Matrix& y, Matrix* dy) {
  CAMRL_CHECK(y.size() == dy->size());
  kernels::Active().activation_backward(int(act), y.data(), dy->data(), std::size_t(y.size()));
}

// ---------------- max pooling ----------------

void MaxPoolForward(int c, int h, int w, int n, const float* x, float* y,
                    std::vector<std::int32_t>* argmax) {
  const int ph = h / 2, pw = w / 2;
  argmax->resize(std::size_t(c) * n * ph * pw);
  std::int32_t* am = argmax->data();
  for (int s = 0; s < n; ++s)
    for (int py = 0; py < ph; ++py)
      for (int px = 0; px < pw; ++px) {
        const std::size_t out = (std::size_t(s) * ph * pw + py * pw + px) * c;
        const std::size_t p00 = (std::size_t(s) * h * w + 2 * py * w + 2 * px) * c;
        const std::size_t cand[4] = {p00, p00 + c, p00 + std::size_t(w) * c,
                                     p00 + std::size_t(w) * c + c};
        for (int ch = 0; ch < c; ++ch) {
          std::size_t best = cand[0] + ch;
          for (int q = 1; q < 4; ++q)
            if (x[cand[q] + ch] > x[best]) best = cand[q] + ch;
          y[out + ch] = x[best];
          am[out + ch] = static_cast<std::int32_t>(best);
        }
      }
}

void MaxPoolBackward(std::size_t x_size, const std::vector<std::int32_t>& argmax,
                     const float* dy, float* dx) {
  std::fill(dx, dx + x_size, 0.f);
  for (std::size_t i = 0; i < argmax.size(); ++i) dx[argmax[i]] += dy[i];
}

// ---------------- batch norm ----------------

void BatchNormForward(Mode mode, float momentum, float eps, const float* gamma,
                      const float* beta, float* running_mean, float* running_var, Matrix* x,
                      BatchNormCache* cache) {
  const int c = static_cast<int>(x->rows());
  const double count = static_cast<double>(x->cols());
  ConstVectorMap g(gamma, c), b(beta, c);
  VectorMap rm(running_mean, c), rv(running_var, c);
  if (mode == Mode::kTrain) {
    cache->mean = x->rowwise().mean();
    Vector var = (x->colwise() - cache->mean).array().square().rowwise().mean();
    cache->inv_std = (var.array() + eps).rsqrt();
    const float unbias = count > 1 ? static_cast<float>(count / (count - 1)) : 1.f;
    rm = momentum * rm + (1.f - momentum) * cache->mean;
    rv = momentum * rv + (1.f - momentum) * unbias * var;
  } else {
    cache->mean = rm;
    cache->inv_std = (rv.array() + eps).rsqrt();
  }
  cache->xhat = (x->colwise() - cache->mean).array().colwise() * cache->inv_std.array();
  *x = (cache->xhat.array().colwise() * g.array()).colwise() + b.array();
}

void BatchNormBackward(Mode mode, const float* gamma, const BatchNormCache& cache, Matrix* d,
                       float* dgamma, float* dbeta) {
  const int c = static_cast<int>(d->rows());
  ConstVectorMap g(gamma, c);
  VectorMap dg(dgamma, c), db(dbeta, c);
  dg += (d->array() * cache.xhat.array()).rowwise().sum().matrix();
  db += d->rowwise().sum();
  Matrix dxhat = d->array().colwise() * g.array();
  if (mode == Mode::kTrain) {
    Vector m1 = dxhat.rowwise().mean();
    Vector m2 = (dxhat.array() * cache.xhat.array()).rowwise().mean();
    dxhat = dxhat - (cache.xhat.array().colwise() * m2.array()).matrix();
    dxhat.colwise() -= m1;
  }
  *d = dxhat.array().colwise() * cache.inv_std.array();
}

// ---------------- dropout ----------------

void DropoutForward(float rate, Rng* rng, FloatBuffer* mask, float* x, std::size_t n) {
  mask->resize(n);
  const float keep_scale = 1.f / (1.f - rate);
  // 16 random bits per element: 4 elements per 64-bit draw.
  const std::uint32_t threshold = static_cast<std::uint32_t>(rate * 65536.f);
  std::size_t i = 0;
  while (i < n) {
    std::uint64_t r = rng->Next();
    for (int q = 0; q < 4 && i < n; ++q, ++i, r >>= 16) {
      const float m = (r & 0xffff) < threshold ? 0.f : keep_scale;
      (*mask)[i] = m;
      x[i] *= m;
    }
  }
}

void DropoutBackward(const FloatBuffer& mask, float* d, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i) d[i] *= mask[i];
}

}  // namespace camrl::nn
