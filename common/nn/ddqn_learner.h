// Double-DQN update rule (van Hasselt et al.), transport-independent.
//
// Per Update(batch): y = r + discount * Q_target(s', argmax_a Q_online(s', a)); loss =
// Huber(Q_online(s, a_taken) - y) averaged over the batch; one optimizer step on the online
// network; then target = tau * online + (1 - tau) * target. Q(s', .) of both networks is
// evaluated in inference mode (as keras-rl's predict_on_batch), Q(s, .) in training mode.
#ifndef CAMRL_COMMON_NN_DDQN_LEARNER_H_
#define CAMRL_COMMON_NN_DDQN_LEARNER_H_

#include <cstdint>
#include <memory>

#include "common/nn/learner_state.h"
#include "common/nn/network.h"
#include "common/nn/optimizer.h"
#include "common/status.h"

namespace camrl::nn {

struct DdqnOptions {
  QNetworkOptions network;          // outputs = number of actions (5 DCS, 7 CCS)
  OptimizerOptions optimizer;       // RMSProp lr 1e-4, rho 0.9, eps 1e-7
  float tau = 1e-3f;                // soft target update after every update
  float huber_delta = 1.f;          // Huber loss delta
  bool double_q = true;             // false: plain DQN target max_a Q_target(s', a)
  std::uint64_t seed = 1;           // weight init (target = copy of online) and dropout
};

// One training batch. Pointers are borrowed for the duration of Update().
struct DdqnBatch {
  const std::uint8_t* obs = nullptr;       // [size x kFrameBytes] frames s
  const std::int32_t* actions = nullptr;   // [size] taken actions in [0, outputs)
  const float* rewards = nullptr;          // [size]
  const std::uint8_t* next_obs = nullptr;  // [size x kFrameBytes] frames s'
  const float* discounts = nullptr;        // [size]: gamma, or 0 at a terminal transition
  int size = 0;
};

struct DdqnStats {
  float loss = 0.f;       // Huber loss of the batch (before the step)
  float mean_q = 0.f;     // mean over the batch of max_a Q_online(s, a)
  float grad_norm = 0.f;  // before clipping
};

class DdqnLearner {
 public:
  explicit DdqnLearner(const DdqnOptions& options);
  ~DdqnLearner();

  // REQUIRES: batch pointers valid, size > 0, actions in range (CHECKed).
  DdqnStats Update(const DdqnBatch& batch);

  // Greedy inference with the online network (inference mode): q row-major [n x outputs].
  void QValues(const Observations& obs, float* q);

  // The TD targets Update() would use for this batch (no state change); y [size].
  void ComputeTargets(const DdqnBatch& batch, float* y);

  QNetwork& online() { return *online_; }
  QNetwork& target() { return *target_; }
  std::int64_t step() const { return step_; }
  Rng& rng() { return rng_; }
  const DdqnOptions& options() const { return options_; }

  // Checkpoint: algorithm "ddqn", networks {online, target}, optimizers {online}.
  LearnerState Snapshot() const;
  // Fails (learner unchanged) on algorithm/signature/shape/optimizer mismatch.
  Status Restore(const LearnerState& state);

 private:
  DdqnOptions options_;
  std::unique_ptr<QNetwork> online_, target_;
  Optimizer optimizer_;
  Rng rng_;
  std::int64_t step_ = 0;
  Matrix q_next_online_, q_next_target_, y_, grad_;
};

}  // namespace camrl::nn

#endif  // CAMRL_COMMON_NN_DDQN_LEARNER_H_
