// First-order optimizers over a contiguous range of a ParamSet, with optional global
// gradient-norm clipping. Keras semantics (the paper's code is Keras).
#ifndef CAMRL_COMMON_NN_OPTIMIZER_H_
#define CAMRL_COMMON_NN_OPTIMIZER_H_

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "common/nn/params.h"
#include "common/nn/tensor.h"

namespace camrl::nn {

class ThreadPool;

enum class OptimizerKind { kRmsProp, kAdam };
const char* OptimizerKindName(OptimizerKind k);  // "rmsprop" | "adam"

struct OptimizerOptions {
  OptimizerKind kind = OptimizerKind::kRmsProp;  // the paper uses RMSProp
  float learning_rate = 1e-4f;  // the paper: DDQN 1e-4; DDPG actor 1e-4, critic 1e-2
  float rho = 0.9f;             // RMSProp: acc = rho * acc + (1 - rho) * g^2
  float beta1 = 0.9f;           // Adam first moment decay
  float beta2 = 0.999f;         // Adam second moment decay
  float epsilon = 1e-7f;        // Keras K.epsilon(); RMSProp: lr * g / (sqrt(acc) + eps)
  float clip_norm = 0.f;        // > 0: scale gradients so their global L2 norm <= clip_norm
};

// Optimizer slots, for checkpoints.
struct OptimizerState {
  std::string kind;                        // OptimizerKindName
  std::int64_t step = 0;                   // updates applied
  std::vector<std::vector<float>> slots;   // RMSProp: {acc}; Adam: {m, v}; each range-sized
};

class Optimizer {
 public:
  // Updates params.values()[begin, end) from params.grads()[begin, end).
  Optimizer(const OptimizerOptions& options, std::size_t begin, std::size_t end);

  // One step, the element-wise update split over `pool` when given (the norm is summed on
  // the calling thread, so the result does not depend on the pool). Returns the gradient
  // norm before clipping.
  float Step(ParamSet* params, ThreadPool* pool = nullptr);

  const OptimizerOptions& options() const { return options_; }
  std::int64_t step() const { return step_; }
  OptimizerState Save() const;
  // False (unchanged) if kind or slot sizes do not match this optimizer.
  bool Load(const OptimizerState& state);

 private:
  OptimizerOptions options_;
  std::size_t begin_, end_;
  std::int64_t step_ = 0;
  FloatBuffer s1_, s2_;
};

// L2 norm of grads [begin, end).
float GradNorm(const ParamSet& params, std::size_t begin, std::size_t end);

}  // namespace camrl::nn

#endif  // CAMRL_COMMON_NN_OPTIMIZER_H_
