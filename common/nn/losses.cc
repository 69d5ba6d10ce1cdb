#include "common/nn/losses.h"

#include "common/status.h"

namespace camrl::nn {

float HuberLoss(const Matrix& pred, const Matrix& target, float delta, Matrix* grad) {
  CAMRL_CHECK(pred.rows() == target.rows() && pred.cols() == target.cols());
  const float inv_n = 1.f / static_cast<float>(pred.cols());
  auto x = (pred - target).array();
  auto ax = x.abs();
  const float loss =
      (ax <= delta).select(0.5f * x.square(), delta * (ax - 0.5f * delta)).sum() * inv_n;
  if (grad != nullptr) *grad = (x.max(-delta).min(delta) * inv_n).matrix();
  return loss;
}

float MseLoss(const Matrix& pred, const Matrix& target, Matrix* grad) {
  CAMRL_CHECK(pred.rows() == target.rows() && pred.cols() == target.cols());
  const float inv = 1.f / static_cast<float>(pred.size());
  auto x = (pred - target).array();
  const float loss = x.square().sum() * inv;
  if (grad != nullptr) *grad = (2.f * inv * x).matrix();
  return loss;
}

}  // namespace camrl::nn
