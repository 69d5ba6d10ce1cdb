#include "common/nn/optimizer.h"

#include <Eigen/Dense>
#include <cmath>

#include "common/nn/kernels.h"
#include "common/nn/thread_pool.h"
#include "common/status.h"

namespace camrl::nn {

const char* OptimizerKindName(OptimizerKind k) {
  return k == OptimizerKind::kRmsProp ? "rmsprop" : "adam";
}

Optimizer::Optimizer(const OptimizerOptions& options, std::size_t begin, std::size_t end)
    : options_(options), begin_(begin), end_(end) {
  CAMRL_CHECK(begin <= end);
  s1_.assign(end - begin, 0.f);
  if (options.kind == OptimizerKind::kAdam) s2_.assign(end - begin, 0.f);
}

float GradNorm(const ParamSet& params, std::size_t begin, std::size_t end) {
  return std::sqrt(kernels::Active().sum_squares(params.grads().data() + begin, end - begin));
}

float Optimizer::Step(ParamSet* params, ThreadPool* pool) {
  CAMRL_CHECK(end_ <= params->size());
  const Eigen::Index n = Eigen::Index(end_ - begin_);
  const kernels::KernelTable& k = kernels::Active();
  const float norm = std::sqrt(k.sum_squares(params->grads().data() + begin_, std::size_t(n)));
  const float clip = options_.clip_norm > 0.f && norm > options_.clip_norm
                         ? options_.clip_norm / norm
                         : 0.f;
  ++step_;
  const float lr = options_.learning_rate, eps = options_.epsilon;
  const float rho = options_.rho, b1 = options_.beta1, b2 = options_.beta2;
  const float t = static_cast<float>(step_);
  const float lr_t = options_.kind == OptimizerKind::kAdam
                         ? lr * std::sqrt(1.f - std::pow(b2, t)) / (1.f - std::pow(b1, t))
                         : 0.f;
  SplitRange(pool, std::size_t(n), 16, 8192, [&](std::size_t begin, std::size_t end) {
    float* p = params->values().data() + begin_ + begin;
    float* g = params->grads().data() + begin_ + begin;
    if (options_.kind == OptimizerKind::kRmsProp)
      k.rmsprop_step(p, g, s1_.data() + begin, end - begin, clip, rho, lr, eps);
    else
      k.adam_step(p, g, s1_.data() + begin, s2_.data() + begin, end - begin, clip, b1, b2, lr_t,
                  eps);
  });
  return norm;
}

OptimizerState Optimizer::Save() const {
  OptimizerState s;
  s.kind = OptimizerKindName(options_.kind);
  s.step = step_;
  s.slots.emplace_back(s1_.begin(), s1_.end());
  if (options_.kind == OptimizerKind::kAdam) s.slots.emplace_back(s2_.begin(), s2_.end());
  return s;
}

bool Optimizer::Load(const OptimizerState& state) {
  if (state.kind != OptimizerKindName(options_.kind)) return false;
  const std::size_t want = options_.kind == OptimizerKind::kAdam ? 2 : 1;
  if (state.slots.size() != want) return false;
  for (const auto& slot : state.slots)
    if (slot.size() != end_ - begin_) return false;
  step_ = state.step;
  s1_.assign(state.slots[0].begin(), state.slots[0].end());
  if (want == 2) s2_.assign(state.slots[1].begin(), state.slots[1].end());
  return true;
}

}  // namespace camrl::nn
