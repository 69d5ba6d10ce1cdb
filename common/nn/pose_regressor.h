// The pose-regression baseline: the paper's CNN (QNetwork with 2 outputs) trained
// supervised to predict (tilt, pan) from the face crop.
//
// Normalisation: the network predicts (tilt / 90, pan / 90); HPID's poses lie in
// [-90, 90] degrees on both axes, so targets are in [-1, 1]. Predict() returns degrees.
#ifndef CAMRL_COMMON_NN_POSE_REGRESSOR_H_
#define CAMRL_COMMON_NN_POSE_REGRESSOR_H_

#include <cstdint>
#include <memory>

#include "common/nn/learner_state.h"
#include "common/nn/network.h"
#include "common/nn/optimizer.h"

namespace camrl::nn {

struct PoseRegressorOptions {
  TrunkOptions trunk;
  OptimizerOptions optimizer;  // RMSProp lr 1e-4
  float degrees_scale = 90.f;  // target = degrees / degrees_scale
  std::uint64_t seed = 1;
};

class PoseRegressor {
 public:
  explicit PoseRegressor(const PoseRegressorOptions& options);
  ~PoseRegressor();

  // One MSE step on n frames; tilt_pan_deg row-major [n x 2]. Returns the loss (normalised
  // units) before the step.
  float Step(const Observations& obs, const float* tilt_pan_deg);
  // Inference: row-major [n x 2] degrees.
  void Predict(const Observations& obs, float* tilt_pan_deg);

  QNetwork& network() { return *net_; }
  LearnerState Snapshot() const;  // algorithm "pose", networks {online}
  Status Restore(const LearnerState& state);

 private:
  PoseRegressorOptions options_;
  std::unique_ptr<QNetwork> net_;
  Optimizer optimizer_;
  Rng rng_;
  std::int64_t step_ = 0;
  Matrix target_, grad_;
};

}  // namespace camrl::nn

#endif  // CAMRL_COMMON_NN_POSE_REGRESSOR_H_
