// Losses averaged over the batch (Keras' reduction), with their gradients.
#ifndef CAMRL_COMMON_NN_LOSSES_H_
#define CAMRL_COMMON_NN_LOSSES_H_

#include "common/nn/tensor.h"

namespace camrl::nn {

// Huber of (prediction - target) elementwise: 0.5 x^2 if |x| <= delta, else
// delta (|x| - 0.5 delta). Returns sum / n_samples; *grad (same shape) gets d/dpred.
float HuberLoss(const Matrix& pred, const Matrix& target, float delta, Matrix* grad);
// Keras mean_squared_error averaged over the batch: sum of (pred - target)^2 / (rows*cols).
float MseLoss(const Matrix& pred, const Matrix& target, Matrix* grad);

}  // namespace camrl::nn

#endif  // CAMRL_COMMON_NN_LOSSES_H_
