// Greedy agents backed by the paper's networks (common/env/agent.h), used by the learner's
// own evaluation and by `camrl eval --agent dqn|ddpg --checkpoint FILE`: the same classes,
// so a checkpoint evaluated offline acts exactly as the learner's network did.
//
//   QNetworkAgent       argmax_a Q(s, a) of a QNetwork (DDQN; dcs, ccs), ties -> lowest a
//   ActorCriticAgent    the deterministic actor mu(s) of an ActorCritic (DDPG; ccs-cont)
//
// Both call the network once per batch, in inference mode (batch norm uses its running
// statistics, no dropout), on the uint8 frames when given (mean subtraction fused into the
// first convolution) or else on the mean-subtracted tensors.
//
// Thread safety: an agent uses its network's forward caches; one thread at a time, and
// not while the network trains.
#ifndef CAMRL_LEARNER_NETWORK_AGENTS_H_
#define CAMRL_LEARNER_NETWORK_AGENTS_H_

#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "common/env/agent.h"
#include "common/nn/learner_state.h"
#include "common/nn/network.h"
#include "common/status.h"

namespace camrl::learner {

// What both agents share: the network, borrowed or owned, the agent's name, and the output
// buffer reused from batch to batch.
template <typename Network>
class NetworkAgent : public env::Agent {
 public:
  // Borrows `net` (must outlive the agent).
  NetworkAgent(Network* net, std::string name) : net_(net), name_(std::move(name)) {}
  // Owns `net`.
  NetworkAgent(std::unique_ptr<Network> net, std::string name)
      : owned_(std::move(net)), net_(owned_.get()), name_(std::move(name)) {}

  std::string name() const override { return name_; }

 protected:
  Network& net() { return *net_; }
  std::vector<float>& output_buffer() { return output_buffer_; }  // reused from batch to batch

 private:
  std::unique_ptr<Network> owned_;  // before net_, which is initialised from it
  Network* net_;
  std::string name_;
  std::vector<float> output_buffer_;
};

class QNetworkAgent final : public NetworkAgent<nn::QNetwork> {
 public:
  using NetworkAgent::NetworkAgent;
  // InvalidArgument when the network's outputs differ from the kind's action count.
  Status Act(const env::AgentInput& input, env::Action* actions) override;
};

class ActorCriticAgent final : public NetworkAgent<nn::ActorCritic> {
 public:
  using NetworkAgent::NetworkAgent;
  // InvalidArgument unless the kind is continuous with the network's action dims.
  Status Act(const env::AgentInput& input, env::Action* actions) override;
};

// Rebuilds the network described by `weights.signature` (as written by network.cc:
// "q_net(outputs=5,act=elu,reg=bn,in=64x64x3)" / "actor_critic(actions=3,...)") and loads
// the tensors. InvalidArgument naming the signature when it cannot be parsed or rebuilt.
StatusOr<std::unique_ptr<nn::QNetwork>> QNetworkFromWeights(const nn::NetworkWeights& weights);
StatusOr<std::unique_ptr<nn::ActorCritic>> ActorCriticFromWeights(
    const nn::NetworkWeights& weights);

// The checkpoint's extra key naming the network to evaluate: "online" (also when absent),
// "target" (learner.eval_target) or kEmaRole (learner.eval_ema_tau).
inline constexpr char kEvalNetworkKey[] = "eval_network";
// The role of the evaluation-only moving average among a checkpoint's networks.
inline constexpr char kEmaRole[] = "ema";

// The index into state.networks of the network to act with: the one
// state.extra[kEvalNetworkKey] names (online by default) or, when `network` is not empty, the
// one with that role. Errors name `path` (the file `state` came from): an unknown role, or a
// role the checkpoint does not have (listing those it has).
StatusOr<std::size_t> SelectEvalNetwork(const nn::LearnerState& state, const std::string& path,
                                        const std::string& network);

// Loads a learner checkpoint file (best.ckpt, ckpt-<step>.pb) and returns the greedy agent
// of the network its extra[kEvalNetworkKey] names (the online one by default), or, when
// `network` is not empty, of the network with that role ("online", "target" or kEmaRole;
// `camrl eval --network`), e.g. to look at the online network of a run that selected its
// moving average. Errors name the file: unreadable/corrupt, wrong algorithm ("ddqn" for
// LoadDqnAgent, "ddpg" for LoadDdpgAgent), an unknown or missing network (listing the roles
// the file has), or a network that does not fit `kind`.
StatusOr<std::unique_ptr<env::Agent>> LoadDqnAgent(const std::string& path, env::EnvKind kind,
                                                   const std::string& network = "");
StatusOr<std::unique_ptr<env::Agent>> LoadDdpgAgent(const std::string& path, env::EnvKind kind,
                                                    const std::string& network = "");
// The network LoadDdpgAgent acts with, itself (for diagnostics that also read its critic),
// with the same errors.
StatusOr<std::unique_ptr<nn::ActorCritic>> LoadDdpgNetwork(const std::string& path, env::EnvKind kind,
                                                            const std::string& network = "");

}  // namespace camrl::learner

#endif  // CAMRL_LEARNER_NETWORK_AGENTS_H_
