#include "common/nn/ddpg_learner.h"

#include <algorithm>

#include "common/nn/losses.h"

namespace camrl::nn {

DdpgLearner::DdpgLearner(const DdpgOptions& options)
    : options_(options),
      online_(std::make_unique<ActorCritic>(options.network, options.seed)),
      target_(std::make_unique<ActorCritic>(options.network, options.seed)),
      actor_opt_(options.actor_optimizer, online_->actor_begin(), online_->params().size()),
      critic_opt_(options.critic_optimizer, 0, online_->actor_begin()),
      actor_trunk_opt_(options.actor_optimizer, 0, online_->trunk_end()),
      rng_(options.seed ^ 0x9e3779b97f4a7c15ULL) {
  CAMRL_CHECK(!options.td3 || (options.network.twin_critic && options.policy_delay >= 1));
}

DdpgLearner::~DdpgLearner() = default;

DdpgStats DdpgLearner::Update(const DdpgBatch& batch) {
  const int n = batch.size;
  CAMRL_CHECK(n > 0 && batch.obs && batch.actions && batch.rewards && batch.next_obs &&
              batch.discounts);
  DdpgStats stats;

  // TD target from the target actor-critic (inference mode), trunk shared by both heads.
  {
    const Matrix& f = target_->ForwardTrunk(Observations::Frames(batch.next_obs, n),
                                            Mode::kInference, nullptr);
    Matrix next_a = target_->ForwardActor(f);
    if (options_.td3 && options_.target_noise > 0.f) {  // target-policy smoothing
      for (Eigen::Index i = 0; i < next_a.size(); ++i) {
        const float e = std::clamp(rng_.Normal(0.f, options_.target_noise), -options_.noise_clip,
                                   options_.noise_clip);
        next_a.data()[i] = std::clamp(next_a.data()[i] + e, -1.f, 1.f);
      }
    }
    const Matrix& q_next = target_->ForwardCritic(f, next_a, 0);
    y_.resize(1, n);
    for (int i = 0; i < n; ++i) y_(0, i) = q_next(0, i);
    if (options_.td3) {
      const Matrix& q2_next = target_->ForwardCritic(f, next_a, 1);
      for (int i = 0; i < n; ++i) y_(0, i) = std::min(y_(0, i), q2_next(0, i));
    }
    for (int i = 0; i < n; ++i) y_(0, i) = batch.rewards[i] + batch.discounts[i] * y_(0, i);
  }

  const bool actor_step = (!options_.td3 || step_ % options_.policy_delay == 0) && step_ >= options_.actor_warmup;
  const bool trunk_step = actor_step && options_.actor_trains_trunk;
  online_->params().ZeroGrad();
  ForwardOnlineTrunk(batch);
  if (options_.critic_steps_first) {
    CriticGradient(batch, &stats);
    critic_opt_.Step(&online_->params(), online_->pool());
    online_->params().ZeroGrad();
    ForwardOnlineTrunk(batch);
    PolicyGradient(n, actor_step, trunk_step, &stats);
    if (actor_step) actor_opt_.Step(&online_->params(), online_->pool());
    if (trunk_step) actor_trunk_opt_.Step(&online_->params(), online_->pool());
  } else {
    // The policy gradient comes first; its trunk part is set aside for the actor-on-trunk
    // optimizer, since the critic's pass accumulates into the same trunk range.
    PolicyGradient(n, actor_step, trunk_step, &stats);
    if (trunk_step) {
      float* g = online_->params().grads().data();
      const std::size_t end = online_->trunk_end();
      policy_trunk_grads_.assign(g, g + end);
      std::fill(g, g + end, 0.f);
    }
    CriticGradient(batch, &stats);
    critic_opt_.Step(&online_->params(), online_->pool());
    if (actor_step) actor_opt_.Step(&online_->params(), online_->pool());
    if (trunk_step) {
      std::copy(policy_trunk_grads_.begin(), policy_trunk_grads_.end(),
                online_->params().grads().data());
      actor_trunk_opt_.Step(&online_->params(), online_->pool());
    }
  }
  target_->SoftUpdateFrom(*online_, options_.tau);
  ++step_;
  return stats;
}

void DdpgLearner::ForwardOnlineTrunk(const DdpgBatch& batch) {
  features_ = online_->ForwardTrunk(Observations::Frames(batch.obs, batch.size), Mode::kTrain, &rng_);
}

void DdpgLearner::PolicyGradient(int n, bool backward, bool trunk, DdpgStats* stats) {
  const Matrix& mu = online_->ForwardActor(features_);
  const Matrix& q_mu = online_->ForwardCritic(features_, mu, 0);
  stats->mean_policy_q = q_mu.mean();
  if (!backward) return;
  d_q_.setConstant(1, n, -1.f / static_cast<float>(n));
  online_->BackwardCritic(d_q_, /*accumulate_params=*/false, trunk ? &d_policy_features_ : nullptr,
                          &d_actions_, 0);
  online_->BackwardActor(d_actions_, options_.preact_penalty, trunk ? &d_actor_features_ : nullptr);
  if (trunk) {
    d_policy_features_ += d_actor_features_;
    online_->BackwardTrunk(d_policy_features_);
  }
}

void DdpgLearner::CriticGradient(const DdpgBatch& batch, DdpgStats* stats) {
  const int n = batch.size;
  actions_ = ConstMatrixMap(batch.actions, options_.network.action_dims, n);
  Matrix grad;
  for (int h = 0; h < online_->critic_heads(); ++h) {
    const Matrix& q = online_->ForwardCritic(features_, actions_, h);
    const float loss = options_.huber_critic ? HuberLoss(q, y_, 1.f, &grad) : MseLoss(q, y_, &grad);
    if (options_.critic_loss_scale != 1.f) grad *= options_.critic_loss_scale;
    if (h == 0) {
      stats->mean_q = q.mean();
      stats->critic_loss = loss;
    }
    online_->BackwardCritic(grad, /*accumulate_params=*/true, h == 0 ? &d_features_ : &d_features2_,
                            nullptr, h);
  }
  if (online_->critic_heads() > 1) d_features_ += d_features2_;
  online_->BackwardTrunk(d_features_);
}

void DdpgLearner::Act(const Observations& obs, float* actions) { online_->Act(obs, actions); }

LearnerState DdpgLearner::Snapshot() const {
  LearnerState s;
  s.algorithm = "ddpg";
  s.networks.push_back(CaptureWeights(*online_, "online"));
  s.networks.push_back(CaptureWeights(*target_, "target"));
  s.optimizers.push_back(actor_opt_.Save());
  s.optimizers.push_back(critic_opt_.Save());
  if (options_.actor_trains_trunk) s.optimizers.push_back(actor_trunk_opt_.Save());
  s.learner_step = step_;
  s.rng_state = rng_.State();
  return s;
}

Status DdpgLearner::Restore(const LearnerState& state) {
  const std::size_t optimizers = options_.actor_trains_trunk ? 3 : 2;
  if (state.algorithm == "ddpg" && state.optimizers.size() != optimizers &&
      (state.optimizers.size() == 2 || state.optimizers.size() == 3)) {
    return InvalidArgumentError(
        std::string("the checkpoint was trained with learner.actor_trains_trunk ") +
        (state.optimizers.size() == 3 ? "true" : "false") + " but this learner has it " +
        (options_.actor_trains_trunk ? "true" : "false") + "; set it to match");
  }
  CAMRL_RETURN_IF_ERROR(CheckLearnerState(state, "ddpg", 2, optimizers));
  ActorCritic online(options_.network, 0), target(options_.network, 0);
  CAMRL_RETURN_IF_ERROR(ApplyWeights(state.networks[0], &online).WithContext("online"));
  CAMRL_RETURN_IF_ERROR(ApplyWeights(state.networks[1], &target).WithContext("target"));
  Optimizer actor = actor_opt_, critic = critic_opt_;
  if (!actor.Load(state.optimizers[0]))
    return InvalidArgumentError("actor optimizer state does not match this learner");
  if (!critic.Load(state.optimizers[1]))
    return InvalidArgumentError("critic optimizer state does not match this learner");
  Optimizer actor_trunk = actor_trunk_opt_;
  if (options_.actor_trains_trunk && !actor_trunk.Load(state.optimizers[2]))
    return InvalidArgumentError("actor-on-trunk optimizer state does not match this learner");
  Rng rng;
  if (!rng.Restore(state.rng_state)) return InvalidArgumentError("bad rng_state");
  online_->CopyFrom(online);
  target_->CopyFrom(target);
  actor_opt_ = actor;
  critic_opt_ = critic;
  actor_trunk_opt_ = actor_trunk;
  rng_ = rng;
  step_ = state.learner_step;
  return Status::Ok();
}

}  // namespace camrl::nn
