#include "actor/policy.h"

#include <algorithm>
#include <string_view>

#include "common/nn/checkpoint/checkpoint.h"

namespace camrl::actor {

StatusOr<std::unique_ptr<ActorPolicy>> ActorPolicy::Create(env::EnvKind kind,
                                                           const nn::TrunkOptions& trunk,
                                                           std::uint64_t seed) {
  std::unique_ptr<nn::Network> net;
  if (env::IsContinuous(kind)) {
    nn::ActorCriticOptions o;
    o.action_dims = env::ContinuousActionDims(kind);
    o.trunk = trunk;
    net = std::make_unique<nn::ActorCritic>(o, seed);
  } else {
    nn::QNetworkOptions o;
    o.outputs = env::NumDiscreteActions(kind);
    o.trunk = trunk;
    net = std::make_unique<nn::QNetwork>(o, seed);
  }
  return std::unique_ptr<ActorPolicy>(new ActorPolicy(kind, std::move(net), seed));
}

ActorPolicy::ActorPolicy(env::EnvKind kind, std::unique_ptr<nn::Network> network,
                         std::uint64_t seed)
    : kind_(kind),
      num_actions_(env::NumDiscreteActions(kind)),
      action_dims_(env::ContinuousActionDims(kind)),
      network_(std::move(network)),
      rng_(seed ^ 0x9e3779b97f4a7c15ULL) {}

Status ActorPolicy::Load(const transport::Weights& weights) {
  std::string_view bytes(reinterpret_cast<const char*>(weights.payload.data()),
                         weights.payload.size());
  Status s = checkpoint::LoadWeights(bytes, network_.get());
  if (!s.ok()) return s.WithContext("weights version " + std::to_string(weights.version));
  version_ = weights.version;
  return Status::Ok();
}

void ActorPolicy::Act(const std::uint8_t* frames, int n, double exploration,
                      env::Action* actions) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  if (num_actions_ > 0) {
    std::uniform_int_distribution<int> any(0, num_actions_ - 1);
    if (!has_weights()) {
      for (int i = 0; i < n; ++i) actions[i] = env::Action::Discrete(any(rng_));
      return;
    }
    // One batched inference for all copies, even those that will explore: the cost is the
    // same per sample and it keeps the RNG stream independent of the network.
    out_.resize(std::size_t(n) * num_actions_);
    static_cast<nn::QNetwork*>(network_.get())->Predict(nn::Observations::Frames(frames, n),
                                                        out_.data());
    for (int i = 0; i < n; ++i) {
      const float* q = out_.data() + std::size_t(i) * num_actions_;
      int a = static_cast<int>(std::max_element(q, q + num_actions_) - q);
      if (unit(rng_) < exploration) a = any(rng_);
      actions[i] = env::Action::Discrete(a);
    }
    return;
  }
  std::uniform_real_distribution<float> box(-1.f, 1.f);
  if (!has_weights()) {
    for (int i = 0; i < n; ++i) actions[i] = env::Action::Continuous(box(rng_), box(rng_), box(rng_));
    return;
  }
  out_.resize(std::size_t(n) * action_dims_);
  static_cast<nn::ActorCritic*>(network_.get())->Act(nn::Observations::Frames(frames, n),
                                                     out_.data());
  std::normal_distribution<float> noise(0.f, static_cast<float>(std::max(0.0, exploration)));
  for (int i = 0; i < n; ++i) {
    float a[3] = {0, 0, 0};
    for (int d = 0; d < action_dims_ && d < 3; ++d) {
      float v = out_[std::size_t(i) * action_dims_ + d];
      if (exploration > 0) v += noise(rng_);
      a[d] = std::clamp(v, -noisy_action_bound_, noisy_action_bound_);
    }
    actions[i] = env::Action::Continuous(a[0], a[1], a[2]);
  }
}

}  // namespace camrl::actor
