#include "learner/learner_core.h"

#include <algorithm>
#include <cmath>

#include "common/config/config.h"
#include "common/config/trunk_options.h"
#include "common/nn/augment.h"
#include "common/nn/checkpoint/checkpoint.h"
#include "common/nn/thread_pool.h"
#include "learner/network_agents.h"

namespace camrl::learner {
namespace {

StatusOr<nn::OptimizerOptions> OptimizerFromConfig(const LearnerConfig& l, float lr) {
  nn::OptimizerOptions o;
  if (l.optimizer() == "rmsprop") {
    o.kind = nn::OptimizerKind::kRmsProp;
  } else if (l.optimizer() == "adam") {
    o.kind = nn::OptimizerKind::kAdam;
  } else {
    return InvalidArgumentError("learner.optimizer: unknown value '" + l.optimizer() + "'");
  }
  o.learning_rate = lr;
  o.clip_norm = l.grad_clip();
  return o;
}

// The network model selection evaluates: the learner's target or online network, or (ema_tau
// > 0) a new moving-average copy of the online one, kept in *ema.
template <typename Learner, typename Network, typename Options>
Network* EvaluatedNetwork(Learner& learner, const Options& network, std::uint64_t seed, bool eval_target,
                          float ema_tau, std::unique_ptr<Network>* ema) {
  if (ema_tau > 0.f) {
    *ema = std::make_unique<Network>(network, seed);
    (*ema)->CopyFrom(learner.online());
    return ema->get();
  }
  return eval_target ? &learner.target() : &learner.online();
}

// The network the actors receive when `network` has a part they do not build (the dueling
// head, the twin critic): the same options with that part off; nullptr when it is off already.
template <typename Network, typename Options>
std::unique_ptr<Network> ActingCopy(Options network, bool Options::*learner_only, std::uint64_t seed) {
  if (!(network.*learner_only)) return nullptr;
  network.*learner_only = false;
  return std::make_unique<Network>(network, seed);
}

Status CheckBatchSizes(const transport::SampleBatch& b, int action_dim, int num_actions) {
  const std::size_t n = b.batch_size;
  if (n == 0) return InvalidArgumentError("empty sample batch");
  if (b.obs.size() != n * kFrameBytes || b.next_obs.size() != n * kFrameBytes ||
      b.rewards.size() != n || b.terminals.size() != n) {
    return InvalidArgumentError("sample batch vectors disagree with batch_size " +
                                std::to_string(n));
  }
  if (static_cast<int>(b.action_dim) != action_dim) {
    return InvalidArgumentError("sample batch action_dim " + std::to_string(b.action_dim) +
                                ", the learner expects " + std::to_string(action_dim));
  }
  if (action_dim == 0) {
    if (b.actions.size() != n) return InvalidArgumentError("sample batch has too few actions");
    for (std::int32_t a : b.actions) {
      if (a < 0 || a >= num_actions) {
        return InvalidArgumentError("sample batch action " + std::to_string(a) + " out of range");
      }
    }
  } else if (b.continuous_actions.size() != n * action_dim) {
    return InvalidArgumentError("sample batch has too few continuous actions");
  } else {
    for (float a : b.continuous_actions) {
      if (!std::isfinite(a)) return InvalidArgumentError("sample batch has a non-finite continuous action");
    }
  }
  for (float r : b.rewards) {
    if (!std::isfinite(r)) return InvalidArgumentError("sample batch has a non-finite reward");
  }
  return Status::Ok();
}

}  // namespace

void TerminalsToDiscounts(const std::vector<std::uint8_t>& terminals, float gamma,
                          std::vector<float>* discounts) {
  discounts->resize(terminals.size());
  for (std::size_t i = 0; i < terminals.size(); ++i) (*discounts)[i] = terminals[i] ? 0.f : gamma;
}

int LearnerThreads(const ExperimentConfig& config, int cores) {
  if (config.learner().threads() > 0) return static_cast<int>(config.learner().threads());
  // A rate-limited actor steps once per few updates and takes a few percent of a core
  // (camrl run's cpu figures show it), so only unthrottled actors are given a core.
  const int unthrottled = config.replay().samples_per_insert() > 0 ? 0 : int(config.run().actors());
  return std::max(1, cores - unthrottled);
}

StatusOr<nn::DdqnOptions> DdqnOptionsFromConfig(const ExperimentConfig& config) {
  const LearnerConfig& l = config.learner();
  nn::DdqnOptions o;
  o.network.outputs = config::NumActions(config);
  if (o.network.outputs < 1) {
    return InvalidArgumentError("learner.algorithm: ddqn needs a discrete env.kind, not '" +
                                config.env().kind() + "'");
  }
  CAMRL_ASSIGN_OR_RETURN(o.network.trunk, config::TrunkOptionsFromConfig(l));
  o.network.trunk.threads = LearnerThreads(config, nn::AvailableCores());
  o.network.dueling = l.dueling();
  CAMRL_ASSIGN_OR_RETURN(o.optimizer, OptimizerFromConfig(l, l.lr()));
  o.tau = l.tau();
  o.huber_delta = l.huber_delta();
  o.seed = l.seed();
  return o;
}

StatusOr<nn::DdpgOptions> DdpgOptionsFromConfig(const ExperimentConfig& config) {
  const LearnerConfig& l = config.learner();
  nn::DdpgOptions o;
  o.network.action_dims = config::ActionDim(config);
  if (o.network.action_dims < 1) {
    return InvalidArgumentError("learner.algorithm: ddpg needs env.kind ccs-cont, not '" +
                                config.env().kind() + "'");
  }
  CAMRL_ASSIGN_OR_RETURN(o.network.trunk, config::TrunkOptionsFromConfig(l));
  o.network.trunk.threads = LearnerThreads(config, nn::AvailableCores());
  CAMRL_ASSIGN_OR_RETURN(o.actor_optimizer, OptimizerFromConfig(l, l.lr()));
  CAMRL_ASSIGN_OR_RETURN(o.critic_optimizer, OptimizerFromConfig(l, l.critic_lr()));
  o.tau = l.tau();
  o.seed = l.seed();
  o.preact_penalty = l.actor_preact_penalty();
  o.actor_trains_trunk = l.actor_trains_trunk();
  o.critic_steps_first = l.critic_steps_first();
  o.critic_loss_scale = l.critic_half_mse() ? 0.5f : 1.f;
  o.actor_warmup = static_cast<std::int64_t>(l.actor_warmup_updates());
  if (l.td3()) {  // its numbers are checked by the config validator (config.cc)
    o.td3 = true;
    o.network.twin_critic = true;
    o.target_noise = l.td3_target_noise();
    o.noise_clip = l.td3_noise_clip();
    o.policy_delay = static_cast<int>(l.td3_policy_delay());
  }
  return o;
}

StatusOr<env::EnvKind> EnvKindFromConfig(const ExperimentConfig& config) {
  StatusOr<env::EnvKind> kind = env::ParseEnvKind(config.env().kind());
  if (!kind.ok()) return kind.status().WithContext("env.kind");
  return kind;
}

double EvalScore(const env::EvalResult& r) {
  if (r.kind == env::EnvKind::kDcs) return r.tilt_error_deg + r.pan_error_deg;
  return r.position_error_px + r.zoom_error_px;
}

StatusOr<std::unique_ptr<LearnerCore>> LearnerCore::Create(const ExperimentConfig& config) {
  std::unique_ptr<LearnerCore> core(new LearnerCore());
  CAMRL_ASSIGN_OR_RETURN(core->kind_, EnvKindFromConfig(config));
  core->algorithm_ = config.learner().algorithm();
  core->gamma_ = config.learner().gamma();
  const std::string& augment = config.learner().augment();
  if (augment == "shift") {
    core->augment_pad_ = static_cast<int>(config.learner().augment_pad());
    if (core->augment_pad_ < 1 || core->augment_pad_ > 16) {
      return InvalidArgumentError("learner.augment_pad: " + std::to_string(core->augment_pad_) +
                                  " is outside 1..16 pixels");
    }
  } else if (!augment.empty()) {
    return InvalidArgumentError("learner.augment: unknown value '" + augment +
                                "' (expected \"\" or shift)");
  }
  core->augment_seed_ = config.learner().seed();
  core->eval_target_ = config.learner().eval_target();
  core->ema_tau_ = config.learner().eval_ema_tau();
  if (!(core->ema_tau_ >= 0.f && core->ema_tau_ <= 1.f) || (core->ema_tau_ > 0.f && core->eval_target_)) {
    return InvalidArgumentError("learner.eval_ema_tau: must be in [0, 1] and not set together "
                                "with learner.eval_target");
  }
  if (core->algorithm_ == "ddqn") {
    if (config.learner().td3()) {
      return InvalidArgumentError("learner.td3: TD3 is a DDPG variant; algorithm is ddqn");
    }
    CAMRL_ASSIGN_OR_RETURN(nn::DdqnOptions o, DdqnOptionsFromConfig(config));
    core->ddqn_ = std::make_unique<nn::DdqnLearner>(o);
    nn::QNetwork* evaluated =
        EvaluatedNetwork(*core->ddqn_, o.network, o.seed, core->eval_target_, core->ema_tau_, &core->ema_q_);
    core->agent_ = std::make_unique<QNetworkAgent>(evaluated, "ddqn");
    core->acting_ = ActingCopy<nn::QNetwork>(o.network, &nn::QNetworkOptions::dueling, o.seed);
  } else if (core->algorithm_ == "ddpg") {
    CAMRL_ASSIGN_OR_RETURN(nn::DdpgOptions o, DdpgOptionsFromConfig(config));
    core->ddpg_ = std::make_unique<nn::DdpgLearner>(o);
    nn::ActorCritic* evaluated =
        EvaluatedNetwork(*core->ddpg_, o.network, o.seed, core->eval_target_, core->ema_tau_, &core->ema_ac_);
    core->agent_ = std::make_unique<ActorCriticAgent>(evaluated, "ddpg");
    core->acting_ac_ = ActingCopy<nn::ActorCritic>(o.network, &nn::ActorCriticOptions::twin_critic, o.seed);
  } else {
    return InvalidArgumentError("learner.algorithm: unknown value '" + core->algorithm_ +
                                "' (expected ddqn or ddpg)");
  }
  return core;
}

std::int64_t LearnerCore::step() const { return ddqn_ ? ddqn_->step() : ddpg_->step(); }

nn::Network* LearnerCore::ema() const {
  if (ema_q_) return ema_q_.get();
  return ema_ac_.get();
}

const nn::Network& LearnerCore::online() const {
  if (ddqn_) return ddqn_->online();
  return ddpg_->online();
}

int LearnerCore::action_dim() const { return ddpg_ ? ddpg_->online().options().action_dims : 0; }

StatusOr<UpdateStats> LearnerCore::Update(const transport::SampleBatch& b) {
  const int num_actions = ddqn_ ? ddqn_->online().options().outputs : 0;
  CAMRL_RETURN_IF_ERROR(CheckBatchSizes(b, action_dim(), num_actions));
  TerminalsToDiscounts(b.terminals, gamma_, &discounts_);
  const std::uint8_t* obs = b.obs.data();
  const std::uint8_t* next_obs = b.next_obs.data();
  if (augment_pad_ > 0) {  // s first, then s', each frame its own offset (nn/augment.h)
    const int n = static_cast<int>(b.batch_size);
    augmented_obs_.resize(b.obs.size());
    augmented_next_obs_.resize(b.next_obs.size());
    nn::Rng rng(nn::AugmentSeed(augment_seed_, step()));
    nn::RandomShiftFrames(obs, n, augment_pad_, &rng, augmented_obs_.data());
    nn::RandomShiftFrames(next_obs, n, augment_pad_, &rng, augmented_next_obs_.data());
    obs = augmented_obs_.data();
    next_obs = augmented_next_obs_.data();
  }
  UpdateStats out;
  if (ddqn_) {
    nn::DdqnBatch batch{obs, b.actions.data(), b.rewards.data(), next_obs,
                        discounts_.data(), static_cast<int>(b.batch_size)};
    nn::DdqnStats s = ddqn_->Update(batch);
    out.loss = s.loss;
    out.mean_q = s.mean_q;
  } else {
    nn::DdpgBatch batch{obs, b.continuous_actions.data(), b.rewards.data(),
                        next_obs, discounts_.data(), static_cast<int>(b.batch_size)};
    nn::DdpgStats s = ddpg_->Update(batch);
    out.loss = s.critic_loss;
    out.mean_q = s.mean_q;
  }
  if (nn::Network* average = ema()) {
    // Update t (1-based) weighs the online network by max(tau, 1/t): the running mean of
    // the networks so far, then an exponential average once t passes 1/tau.
    const float t = static_cast<float>(step());
    average->SoftUpdateFrom(online(), std::max(ema_tau_, 1.f / t));
  }
  return out;
}

StatusOr<env::EvalResult> LearnerCore::Evaluate(std::shared_ptr<const env::EnvData> data,
                                                const env::EvalOptions& options) {
  return env::Evaluate(kind_, std::move(data), *agent_, options);
}

std::string LearnerCore::SerializeOnlineWeights(std::int64_t version) const {
  if (acting_) {
    ddqn_->online().FoldDuelingInto(acting_.get());
    return checkpoint::SerializeWeights(*acting_, version, step());
  }
  if (acting_ac_) {
    ddpg_->online().FoldTwinInto(acting_ac_.get());
    return checkpoint::SerializeWeights(*acting_ac_, version, step());
  }
  if (ddqn_) return checkpoint::SerializeWeights(ddqn_->online(), version, step());
  return checkpoint::SerializeWeights(ddpg_->online(), version, step());
}

std::uint64_t LearnerCore::architecture_hash() const {
  if (acting_) return acting_->signature_hash();
  if (acting_ac_) return acting_ac_->signature_hash();
  return ddqn_ ? ddqn_->online().signature_hash() : ddpg_->online().signature_hash();
}

nn::LearnerState LearnerCore::Snapshot() const {
  nn::LearnerState state = ddqn_ ? ddqn_->Snapshot() : ddpg_->Snapshot();
  if (eval_target_) state.extra[kEvalNetworkKey] = "target";
  if (const nn::Network* average = ema()) {
    state.networks.push_back(nn::CaptureWeights(*average, kEmaRole));
    state.extra[kEvalNetworkKey] = kEmaRole;
  }
  return state;
}

Status LearnerCore::Restore(const nn::LearnerState& state) {
  auto it = std::find_if(state.networks.begin(), state.networks.end(),
                         [](const nn::NetworkWeights& w) { return w.role == kEmaRole; });
  nn::Network* average = ema();
  if (average == nullptr) {
    if (it != state.networks.end()) {
      return InvalidArgumentError(
          "the checkpoint holds an evaluation moving average (learner.eval_ema_tau) but this "
          "learner keeps none; set learner.eval_ema_tau to resume it");
    }
    return ddqn_ ? ddqn_->Restore(state) : ddpg_->Restore(state);
  }
  if (it == state.networks.end()) {
    return InvalidArgumentError(
        "learner.eval_ema_tau is set but the checkpoint has no '" + std::string(kEmaRole) +
        "' network (it was written without the option); unset learner.eval_ema_tau to resume it");
  }
  // Check the average's tensors first, so a failure anywhere leaves the learner unchanged.
  std::unique_ptr<nn::Network> loaded;
  if (ema_q_) {
    loaded = std::make_unique<nn::QNetwork>(ema_q_->options(), 0);
  } else {
    loaded = std::make_unique<nn::ActorCritic>(ema_ac_->options(), 0);
  }
  CAMRL_RETURN_IF_ERROR(nn::ApplyWeights(*it, loaded.get()).WithContext(kEmaRole));
  nn::LearnerState rest = state;
  rest.networks.erase(rest.networks.begin() + (it - state.networks.begin()));
  CAMRL_RETURN_IF_ERROR(ddqn_ ? ddqn_->Restore(rest) : ddpg_->Restore(rest));
  average->CopyFrom(*loaded);
  return Status::Ok();
}

}  // namespace camrl::learner
