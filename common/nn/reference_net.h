// Test helper: a naive double-precision forward pass of the paper's networks, written
// straight from the definitions (direct convolution loops, explicit BN, act, max-pool;
// no im2col, no fusion). Numeric differences of it at eps 1e-6 are the reference that the
// engine's analytic gradients are checked against.
#ifndef CAMRL_COMMON_NN_REFERENCE_NET_H_
#define CAMRL_COMMON_NN_REFERENCE_NET_H_

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "common/nn/layers.h"
#include "common/nn/params.h"

namespace camrl::nn::testing {

using DVec = std::vector<double>;

inline double ActD(Act act, double v) {
  switch (act) {
    case Act::kElu: return v > 0 ? v : std::expm1(v);
    case Act::kRelu: return v > 0 ? v : 0;
    case Act::kTanh: return std::tanh(v);
    case Act::kLinear: return v;
  }
  return v;
}

// conv -> [BN] -> act -> maxpool 2 on x [n][h][w][cin] (NHWC); returns [n][ph][pw][cout].
inline DVec RefBlock(const ConvGeometry& g, int n, bool bn, bool train, Act act,
                     const double* w, const double* b, const double* gamma, const double* beta,
                     const double* rm, const double* rv, const DVec& x) {
  const int oh = g.oh(), ow = g.ow(), c = g.cout;
  DVec y(std::size_t(n) * oh * ow * c);
  for (int s = 0; s < n; ++s)
    for (int oy = 0; oy < oh; ++oy)
      for (int ox = 0; ox < ow; ++ox)
        for (int o = 0; o < c; ++o) {
          double acc = b[o];
          for (int ky = 0; ky < g.k; ++ky)
            for (int kx = 0; kx < g.k; ++kx)
              for (int ci = 0; ci < g.cin; ++ci)
                acc += w[((ky * g.k + kx) * g.cin + ci) * c + o] *
                       x[((std::size_t(s) * g.h + oy * g.stride + ky) * g.w + ox * g.stride +
                          kx) * g.cin + ci];
          y[((std::size_t(s) * oh + oy) * ow + ox) * c + o] = acc;
        }
  const std::size_t count = std::size_t(n) * oh * ow;
  if (bn)
    for (int o = 0; o < c; ++o) {
      double mean = rm[o], var = rv[o];
      if (train) {
        mean = 0, var = 0;
        for (std::size_t i = 0; i < count; ++i) mean += y[i * c + o];
        mean /= double(count);
        for (std::size_t i = 0; i < count; ++i) var += std::pow(y[i * c + o] - mean, 2);
        var /= double(count);
      }
      for (std::size_t i = 0; i < count; ++i)
        y[i * c + o] = gamma[o] * (y[i * c + o] - mean) / std::sqrt(var + 1e-3) + beta[o];
    }
  for (double& v : y) v = ActD(act, v);
  const int ph = oh / 2, pw = ow / 2;
  DVec out(std::size_t(n) * ph * pw * c);
  for (int s = 0; s < n; ++s)
    for (int py = 0; py < ph; ++py)
      for (int px = 0; px < pw; ++px)
        for (int o = 0; o < c; ++o) {
          double m = -1e300;
          for (int dy = 0; dy < 2; ++dy)
            for (int dx = 0; dx < 2; ++dx)
              m = std::max(m, y[((std::size_t(s) * oh + 2 * py + dy) * ow + 2 * px + dx) * c + o]);
          out[((std::size_t(s) * ph + py) * pw + px) * c + o] = m;
        }
  return out;
}

// y [n][out] = act(W x + b) with W the Keras kernel (in, out) row-major.
inline DVec RefDense(int in, int out, int n, Act act, const double* w, const double* b,
                     const DVec& x) {
  DVec y(std::size_t(n) * out);
  for (int s = 0; s < n; ++s)
    for (int o = 0; o < out; ++o) {
      double acc = b[o];
      for (int i = 0; i < in; ++i) acc += w[std::size_t(i) * out + o] * x[std::size_t(s) * in + i];
      y[std::size_t(s) * out + o] = ActD(act, acc);
    }
  return y;
}

// Named access to a network's parameters as doubles.
class RefParams {
 public:
  RefParams(const ParamSet& p, const ParamSet& buffers) : p_(&p), buf_(&buffers) {
    values.assign(p.values().begin(), p.values().end());
    bufs.assign(buffers.values().begin(), buffers.values().end());
  }
  const double* operator()(const std::string& name) const {
    const TensorInfo* t = p_->Find(name);
    if (t != nullptr) return values.data() + t->offset;
    t = buf_->Find(name);
    return t != nullptr ? bufs.data() + t->offset : nullptr;
  }
  DVec values, bufs;

 private:
  const ParamSet* p_;
  const ParamSet* buf_;
};

// Trunk features [n][128] of mean-subtracted inputs x [n][64][64][3]. `masks` (empty, or
// one per block): dropout masks multiplied into each block's output.
inline DVec RefTrunk(const RefParams& P, int n, bool bn, bool train, Act act, const DVec& x,
                     const std::vector<const FloatBuffer*>& masks = {}) {
  const ConvGeometry g[3] = {{64, 64, 3, 5, 2, 16}, {15, 15, 16, 3, 1, 32}, {6, 6, 32, 3, 1, 64}};
  DVec h = x;
  for (int l = 0; l < 3; ++l) {
    const std::string name = "conv" + std::to_string(l + 1);
    h = RefBlock(g[l], n, bn, train, act, P(name + "/kernel"), P(name + "/bias"),
                 P(name + "_bn/gamma"), P(name + "_bn/beta"), P(name + "_bn/moving_mean"),
                 P(name + "_bn/moving_variance"), h);
    if (!masks.empty())
      for (std::size_t i = 0; i < h.size(); ++i) h[i] *= (*masks[l])[i];
  }
  return RefDense(256, 128, n, act, P("fc1/kernel"), P("fc1/bias"), h);
}

}  // namespace camrl::nn::testing

#endif  // CAMRL_COMMON_NN_REFERENCE_NET_H_
