// The actor's behaviour policy: a local copy of the learner's network (QNetwork for the
// discrete kinds, ActorCritic for ccs-cont), refreshed from broadcast weights, acting on a
// whole batch of environment copies in one inference call, with exploration on top
// (epsilon-greedy for DDQN, clipped Gaussian noise for DDPG).
//
// Not thread-safe: one policy per actor loop.
#ifndef CAMRL_ACTOR_POLICY_H_
#define CAMRL_ACTOR_POLICY_H_

#include <cstdint>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "common/env/env.h"
#include "common/nn/network.h"
#include "common/status.h"
#include "common/messages/messages.h"
#include "idl/config.pb.h"

namespace camrl::actor {

class ActorPolicy {
 public:
  // kind: the env kind (discrete action count or continuous dims follow from it).
  static StatusOr<std::unique_ptr<ActorPolicy>> Create(env::EnvKind kind,
                                                       const nn::TrunkOptions& trunk,
                                                       std::uint64_t seed);

  // Architecture signature hash of the local network (WeightsSubscriber filter).
  std::uint64_t architecture_hash() const { return network_->signature_hash(); }
  const std::string& signature() const { return network_->signature(); }

  // Loads the checkpoint payload into the local network. On error (which names the
  // problem) the previous weights stay in use.
  Status Load(const transport::Weights& weights);
  bool has_weights() const { return version_ > 0; }
  // 1 (default: the policy's range) or env::kMaxUnclippedAction (actor.clip_noisy_action
  // false, keras-rl's unclipped noise); must match the env's max_continuous_action.
  void set_noisy_action_bound(float bound) { noisy_action_bound_ = bound; }
  float noisy_action_bound() const { return noisy_action_bound_; }
  std::uint64_t version() const { return version_; }

  // n actions for n frames (n * kFrameBytes). exploration: epsilon in [0, 1] for discrete
  // kinds (with probability epsilon a uniform action), Gaussian sigma for continuous ones
  // (a = clip(mu + N(0, sigma^2), -b, b) per component, b = noisy_action_bound()). Without
  // weights every action is uniformly random (discrete) or uniform in [-1, 1]^3 (continuous).
  void Act(const std::uint8_t* frames, int n, double exploration, env::Action* actions);

 private:
  ActorPolicy(env::EnvKind kind, std::unique_ptr<nn::Network> network, std::uint64_t seed);

  env::EnvKind kind_;
  int num_actions_;  // 0 when continuous
  int action_dims_;  // 0 when discrete
  std::unique_ptr<nn::Network> network_;
  std::uint64_t version_ = 0;
  float noisy_action_bound_ = 1.f;
  std::mt19937_64 rng_;
  std::vector<float> out_;
};

}  // namespace camrl::actor

#endif  // CAMRL_ACTOR_POLICY_H_
