// DDPG update rule (Lillicrap et al.), transport-independent.
//
// Per Update(batch), by default all gradients taken at the same parameters (before either
// step; with critic_steps_first, keras-rl's order, see DdpgOptions):
//   critic: y = r + discount * Q'(s', mu'(s')) from the target network (inference mode);
//           loss = MSE(Q(s, a) - y); gradients into the critic head AND the shared trunk.
//   actor:  maximise Q(s, mu(s)): d(-mean Q)/d(action) through the critic's action input,
//           back through the actor head only (see ActorCritic for why the trunk is not),
//           or with actor_trains_trunk also into the trunk, along both of its paths to Q
//           (the features feed the critic head directly and through the actor head).
//   then one RMSProp step each (actor lr 1e-4, critic lr 1e-2) and the soft target update;
//   with actor_trains_trunk the trunk takes a second step, on the policy gradient, from an
//   optimizer of the actor's settings with its own slots (the Keras model: two optimizers
//   over the shared layers).
// The trunk is run once on s in training mode and its features serve both heads.
//
// TD3 (Fujimoto et al. 2018; beyond the paper, off by default; needs network.twin_critic):
//   y = r + discount * min_k Q'_k(s', clip(mu'(s') + clip(N(0, target_noise), +-noise_clip)))
//   both critic heads regress on the same y (their trunk gradients summed); the actor
//   climbs Q_1 and steps only every policy_delay-th update. The soft target update stays
//   after every update, as in the paper's DDPG.
#ifndef CAMRL_COMMON_NN_DDPG_LEARNER_H_
#define CAMRL_COMMON_NN_DDPG_LEARNER_H_

#include <cstdint>
#include <memory>
#include <vector>

#include "common/nn/learner_state.h"
#include "common/nn/network.h"
#include "common/nn/optimizer.h"
#include "common/status.h"

namespace camrl::nn {

struct DdpgOptions {
  ActorCriticOptions network;
  OptimizerOptions actor_optimizer;                 // RMSProp lr 1e-4
  OptimizerOptions critic_optimizer = [] {          // RMSProp lr 1e-2
    OptimizerOptions o;
    o.learning_rate = 1e-2f;
    return o;
  }();
  float tau = 1e-3f;        // soft update of the target actor-critic after every update
  bool huber_critic = false;  // false: MSE critic loss; true: Huber delta 1
  // The critic's loss is critic_loss_scale * that loss: 0.5 with MSE is keras-rl's (its
  // huber_loss with delta_clip infinity). DdpgStats::critic_loss stays unscaled.
  float critic_loss_scale = 1.f;
  bool td3 = false;           // see the file comment; REQUIRES network.twin_critic
  float target_noise = 0.2f;  // TD3 target-policy smoothing sigma (action units)
  float noise_clip = 0.5f;    // ... clipped to +-noise_clip
  int policy_delay = 2;       // TD3: actor steps on updates 0, d, 2d, ... (>= 1)
  // Beyond the paper, off by default: + preact_penalty * mean_batch |u|^2 on the actor's
  // loss, u its pre-tanh output, so a command pinned at +-1 can leave the bound.
  float preact_penalty = 0.f;
  // The authors' code (rl_control/models.py): the actor's trainable weights include the
  // shared trunk, so the policy gradient trains it too. false: critic-only trunk.
  bool actor_trains_trunk = false;
  // keras-rl's DDPGAgent.backward (the authors' trainer) steps the critic first and then
  // takes the policy gradient at the stepped parameters, from a second training-mode pass
  // of the trunk (which moves the batch-norm averages a second time, as Keras's actor
  // updates do). false: one trunk pass, both gradients at the same parameters.
  bool critic_steps_first = false;
  // Beyond the paper, 0 by default: updates 0 .. actor_warmup - 1 step the critic (and the
  // trunk, from the critic's loss) but neither the actor nor, with actor_trains_trunk, the
  // trunk from the policy gradient; keras-rl's nb_steps_warmup_actor past the critic's.
  std::int64_t actor_warmup = 0;
  std::uint64_t seed = 1;
};

struct DdpgBatch {
  const std::uint8_t* obs = nullptr;       // [size x kFrameBytes]
  const float* actions = nullptr;          // [size x action_dims] row-major, in [-1, 1]
  const float* rewards = nullptr;          // [size]
  const std::uint8_t* next_obs = nullptr;  // [size x kFrameBytes]
  const float* discounts = nullptr;        // [size]
  int size = 0;
};

struct DdpgStats {
  float critic_loss = 0.f;
  float mean_q = 0.f;        // mean Q(s, a) of the batch actions
  float mean_policy_q = 0.f; // mean Q(s, mu(s)) (what the actor maximises)
};

class DdpgLearner {
 public:
  explicit DdpgLearner(const DdpgOptions& options);
  ~DdpgLearner();

  DdpgStats Update(const DdpgBatch& batch);
  // Deterministic policy of the online actor (inference mode), row-major [n x dims].
  void Act(const Observations& obs, float* actions);

  ActorCritic& online() { return *online_; }
  ActorCritic& target() { return *target_; }
  std::int64_t step() const { return step_; }
  Rng& rng() { return rng_; }
  const DdpgOptions& options() const { return options_; }

  // Checkpoint: algorithm "ddpg", networks {online, target}, optimizers {actor, critic}
  // and, with actor_trains_trunk, {..., actor-on-trunk}.
  LearnerState Snapshot() const;
  Status Restore(const LearnerState& state);

 private:
  // Training-mode trunk pass of the online network on the batch into features_.
  void ForwardOnlineTrunk(const DdpgBatch& batch);
  // Q(s, mu(s)) on features_ into stats->mean_policy_q and, if backward, d(-mean Q) into the
  // actor head's gradients and, with trunk, the trunk's (both of its paths to Q).
  void PolicyGradient(int n, bool backward, bool trunk, DdpgStats* stats);
  // MSE (or Huber) of Q(s, a) against y_ on features_, into the critic head(s) and trunk.
  void CriticGradient(const DdpgBatch& batch, DdpgStats* stats);

  DdpgOptions options_;
  std::unique_ptr<ActorCritic> online_, target_;
  Optimizer actor_opt_, critic_opt_;
  Optimizer actor_trunk_opt_;  // [0, trunk_end), stepped only with actor_trains_trunk
  Rng rng_;
  std::int64_t step_ = 0;
  Matrix actions_, y_, d_q_, d_actions_, d_features_, d_features2_, features_;
  Matrix d_policy_features_, d_actor_features_;
  std::vector<float> policy_trunk_grads_;  // the trunk's policy gradient, set aside
};

}  // namespace camrl::nn

#endif  // CAMRL_COMMON_NN_DDPG_LEARNER_H_
