// The transport-free heart of the learner: one Double-DQN or DDPG learner built from the
// experiment config, fed with replay batches, evaluated greedily, snapshotted for
// checkpoints and serialised for weight broadcasts. The service (learner_service.h) adds
// the loop, the run directory and the transport around it.
#ifndef CAMRL_LEARNER_LEARNER_CORE_H_
#define CAMRL_LEARNER_LEARNER_CORE_H_

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "common/env/agent.h"
#include "common/env/env_config.h"
#include "common/env/evaluate.h"
#include "common/nn/ddpg_learner.h"
#include "common/nn/ddqn_learner.h"
#include "common/status.h"
#include "common/messages/messages.h"
#include "idl/config.pb.h"

namespace camrl::learner {

// discounts[i] = terminals[i] ? 0 : gamma (a terminal transition has no bootstrap).
void TerminalsToDiscounts(const std::vector<std::uint8_t>& terminals, float gamma,
                          std::vector<float>* discounts);

// The learners' options from a validated config (learner.* hyper-parameters).
StatusOr<nn::DdqnOptions> DdqnOptionsFromConfig(const ExperimentConfig& config);
StatusOr<nn::DdpgOptions> DdpgOptionsFromConfig(const ExperimentConfig& config);
// Env kind of the config (env.kind); its reward and dynamics options are
// env::EnvOptionsFromConfig, the same function the actors build their simulators with; the
// learner evaluates with env::EvaluationEnvOptionsFromConfig (the same without env.randomise).
StatusOr<env::EnvKind> EnvKindFromConfig(const ExperimentConfig& config);
using env::EnvOptionsFromConfig;
using env::EvaluationEnvOptionsFromConfig;

// learner.threads resolved: the count itself, or for 0 (auto) the cores this process may
// use (`cores`) less one per actor that runs unthrottled (replay.samples_per_insert 0),
// at least 1.
int LearnerThreads(const ExperimentConfig& config, int cores);

// Lower is better: DCS tilt + pan error (degrees), CCS position + zoom error (pixels).
// The paper's model selection criterion.
double EvalScore(const env::EvalResult& result);

struct UpdateStats {
  float loss = 0;    // DDQN Huber loss / DDPG critic loss
  float mean_q = 0;  // DDQN mean max_a Q(s, a) / DDPG mean Q(s, a)
};

class LearnerCore {
 public:
  // InvalidArgument for a config whose algorithm / env kind / options are not usable.
  static StatusOr<std::unique_ptr<LearnerCore>> Create(const ExperimentConfig& config);

  // One update on a replay batch. InvalidArgument (learner unchanged) when the batch does
  // not fit: empty, vector sizes disagreeing with batch_size, wrong action kind or range.
  StatusOr<UpdateStats> Update(const transport::SampleBatch& batch);

  const std::string& algorithm() const { return algorithm_; }  // "ddqn" | "ddpg"
  env::EnvKind kind() const { return kind_; }
  std::int64_t step() const;
  // 0 discrete, 3 continuous (the replies' action_dim).
  int action_dim() const;

  // The greedy agent of the online network, or with learner.eval_target of the target
  // network, or with learner.eval_ema_tau of the evaluation-only moving average (borrowed:
  // valid while this core lives; do not use it during Update).
  env::Agent& greedy_agent() { return *agent_; }
  // Evaluate() of the greedy agent.
  StatusOr<env::EvalResult> Evaluate(std::shared_ptr<const env::EnvData> data,
                                     const env::EvalOptions& options);

  // The weights payload of the online network (DDQN) / online actor-critic (DDPG). With
  // learner.dueling the payload is the equal plain-head network (a plain q_net signature),
  // so actors act on the same Q without knowing the head; checkpoints keep the dueling net.
  // With learner.td3 it is the single-critic network with the same actor and trunk.
  std::string SerializeOnlineWeights(std::int64_t version) const;
  std::uint64_t architecture_hash() const;

  // With learner.eval_target, extra[kEvalNetworkKey] = "target", so whatever evaluates the
  // checkpoint (the final report, `camrl eval`) evaluates the network selection looked at.
  // With learner.eval_ema_tau the moving average is one more network, role kEmaRole, and
  // extra[kEvalNetworkKey] = kEmaRole. Restore refuses a checkpoint that has the average
  // when this learner keeps none, and the other way round, naming the option.
  nn::LearnerState Snapshot() const;
  Status Restore(const nn::LearnerState& state);

 private:
  LearnerCore() = default;

  std::string algorithm_;
  env::EnvKind kind_ = env::EnvKind::kDcs;
  float gamma_ = 0.95f;
  std::unique_ptr<nn::DdqnLearner> ddqn_;
  std::unique_ptr<nn::DdpgLearner> ddpg_;
  std::unique_ptr<env::Agent> agent_;
  bool eval_target_ = false;  // learner.eval_target: agent_ is on the target network
  // learner.eval_ema_tau (0 = off): the evaluation-only moving average of the online
  // network, one of the two by algorithm; agent_ is on it.
  float ema_tau_ = 0;
  std::unique_ptr<nn::QNetwork> ema_q_;
  std::unique_ptr<nn::ActorCritic> ema_ac_;
  nn::Network* ema() const;  // nullptr when off
  const nn::Network& online() const;
  std::vector<float> discounts_;  // reused per batch
  // learner.dueling: the plain-head network equal to the dueling online net, refreshed by
  // SerializeOnlineWeights (actors build plain heads; see QNetwork::FoldDuelingInto).
  mutable std::unique_ptr<nn::QNetwork> acting_;
  // learner.td3: the single-critic network with the online actor (FoldTwinInto), what the
  // actors receive, so they need no critic option.
  mutable std::unique_ptr<nn::ActorCritic> acting_ac_;
  // learner.augment "shift": pixels of the random shift (0 = off) and the stream's seed.
  int augment_pad_ = 0;
  std::uint64_t augment_seed_ = 0;
  std::vector<std::uint8_t> augmented_obs_, augmented_next_obs_;  // reused per batch
};

}  // namespace camrl::learner

#endif  // CAMRL_LEARNER_LEARNER_CORE_H_
