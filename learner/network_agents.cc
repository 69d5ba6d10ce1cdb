#include "learner/network_agents.h"

#include <algorithm>
#include <cstdlib>

#include "common/nn/checkpoint/checkpoint.h"

namespace camrl::learner {
namespace {

nn::Observations ObservationsOf(const env::AgentInput& input) {
  if (input.frames != nullptr) return nn::Observations::Frames(input.frames, input.n);
  return nn::Observations::Tensors(input.tensors, input.n);
}

Status CheckInput(const env::AgentInput& input) {
  if (input.n < 0) return InvalidArgumentError("negative batch size");
  if (input.n > 0 && input.frames == nullptr && input.tensors == nullptr) {
    return InvalidArgumentError("a network agent needs frames or tensors");
  }
  return Status::Ok();
}

// The value of "key=" inside a signature, up to the next ',' or ')'; "" when absent.
std::string SignatureField(const std::string& signature, const std::string& key) {
  std::size_t at = signature.find(key + "=");
  if (at == std::string::npos) return "";
  at += key.size() + 1;
  std::size_t end = signature.find_first_of(",)", at);
  return signature.substr(at, end == std::string::npos ? std::string::npos : end - at);
}

StatusOr<nn::TrunkOptions> TrunkFromSignature(const std::string& signature) {
  nn::TrunkOptions trunk;
  const std::string act = SignatureField(signature, "act");
  if (act == "elu") {
    trunk.activation = nn::Activation::kElu;
  } else if (act == "relu") {
    trunk.activation = nn::Activation::kRelu;
  } else {
    return InvalidArgumentError("network signature '" + signature + "': unknown act '" + act + "'");
  }
  const std::string reg = SignatureField(signature, "reg");
  bool found = false;
  for (nn::Regularization r : {nn::Regularization::kNone, nn::Regularization::kDropout,
                               nn::Regularization::kBatchNorm,
                               nn::Regularization::kBatchNormDropout}) {
    if (reg == nn::RegularizationName(r)) {
      trunk.regularization = r;
      found = true;
    }
  }
  if (!found) {
    return InvalidArgumentError("network signature '" + signature + "': unknown reg '" + reg + "'");
  }
  return trunk;
}

StatusOr<int> PositiveField(const std::string& signature, const std::string& key) {
  const std::string text = SignatureField(signature, key);
  char* end = nullptr;
  long v = std::strtol(text.c_str(), &end, 10);
  if (text.empty() || *end != '\0' || v < 1 || v > 1024) {
    return InvalidArgumentError("network signature '" + signature + "': bad " + key + " '" +
                                text + "'");
  }
  return static_cast<int>(v);
}

template <typename Net>
Status CheckAndApply(const nn::NetworkWeights& weights, Net* net) {
  if (net->signature() != weights.signature) {
    return InvalidArgumentError("network signature '" + weights.signature +
                                "' rebuilds as '" + net->signature() + "'");
  }
  return nn::ApplyWeights(weights, net);
}

// The checkpoint and the network in it to evaluate (see kEvalNetworkKey).
struct EvalState {
  nn::LearnerState state;
  std::size_t network = 0;  // index into state.networks
};

StatusOr<EvalState> LoadEvalNetwork(const std::string& path, const char* algorithm,
                                    const std::string& network) {
  EvalState out;
  CAMRL_ASSIGN_OR_RETURN(out.state, checkpoint::LoadCheckpointFile(path));
  if (out.state.algorithm != algorithm) {
    return InvalidArgumentError(path + ": checkpoint of algorithm '" + out.state.algorithm +
                                "', expected '" + algorithm + "'");
  }
  CAMRL_ASSIGN_OR_RETURN(out.network, SelectEvalNetwork(out.state, path, network));
  return out;
}

}  // namespace

StatusOr<std::size_t> SelectEvalNetwork(const nn::LearnerState& state, const std::string& path,
                                        const std::string& network) {
  auto it = state.extra.find(kEvalNetworkKey);
  const std::string named = it == state.extra.end() ? "online" : it->second;
  const std::string role = network.empty() ? named : network;
  if (role != "online" && role != "target" && role != kEmaRole) {
    return InvalidArgumentError(path + ": " +
                                (network.empty() ? "checkpoint names eval network '"
                                                 : "--network '") +
                                role + "' (expected online, target or " + kEmaRole + ")");
  }
  std::string roles;
  for (std::size_t i = 0; i < state.networks.size(); ++i) {
    if (state.networks[i].role == role) return i;
    roles += (roles.empty() ? "" : ", ") + state.networks[i].role;
  }
  return InvalidArgumentError(path + ": checkpoint has no '" + role + "' network (it has: " +
                              roles + ")");
}

Status QNetworkAgent::Act(const env::AgentInput& input, env::Action* actions) {
  CAMRL_RETURN_IF_ERROR(CheckInput(input));
  const int outputs = net().options().outputs;
  if (env::IsContinuous(input.kind) || env::NumDiscreteActions(input.kind) != outputs) {
    return InvalidArgumentError("a Q network with " + std::to_string(outputs) +
                                " outputs cannot act in " + env::EnvKindName(input.kind));
  }
  if (input.n == 0) return Status::Ok();
  output_buffer().resize(static_cast<std::size_t>(input.n) * outputs);
  net().Predict(ObservationsOf(input), output_buffer().data());
  for (int i = 0; i < input.n; ++i) {
    const float* row = output_buffer().data() + static_cast<std::size_t>(i) * outputs;
    actions[i] = env::Action::Discrete(static_cast<int>(std::max_element(row, row + outputs) - row));
  }
  return Status::Ok();
}

Status ActorCriticAgent::Act(const env::AgentInput& input, env::Action* actions) {
  CAMRL_RETURN_IF_ERROR(CheckInput(input));
  const int dims = net().options().action_dims;
  if (!env::IsContinuous(input.kind) || env::ContinuousActionDims(input.kind) != dims) {
    return InvalidArgumentError("an actor with " + std::to_string(dims) +
                                " action dims cannot act in " + env::EnvKindName(input.kind));
  }
  if (input.n == 0) return Status::Ok();
  output_buffer().resize(static_cast<std::size_t>(input.n) * dims);
  net().Act(ObservationsOf(input), output_buffer().data());
  for (int i = 0; i < input.n; ++i) {
    const float* a = output_buffer().data() + static_cast<std::size_t>(i) * dims;
    actions[i] = env::Action::Continuous(a[0], a[1], a[2]);
  }
  return Status::Ok();
}

StatusOr<std::unique_ptr<nn::QNetwork>> QNetworkFromWeights(const nn::NetworkWeights& weights) {
  if (weights.signature.rfind("q_net(", 0) != 0) {
    return InvalidArgumentError("network signature '" + weights.signature + "' is not a q_net");
  }
  nn::QNetworkOptions options;
  CAMRL_ASSIGN_OR_RETURN(options.outputs, PositiveField(weights.signature, "outputs"));
  CAMRL_ASSIGN_OR_RETURN(options.trunk, TrunkFromSignature(weights.signature));
  const std::string head = SignatureField(weights.signature, "head");  // "" = plain
  if (!head.empty() && head != "dueling") {
    return InvalidArgumentError("network signature '" + weights.signature + "': unknown head '" +
                                head + "'");
  }
  options.dueling = head == "dueling";
  auto net = std::make_unique<nn::QNetwork>(options, /*seed=*/1);
  CAMRL_RETURN_IF_ERROR(CheckAndApply(weights, net.get()));
  return net;
}

StatusOr<std::unique_ptr<nn::ActorCritic>> ActorCriticFromWeights(
    const nn::NetworkWeights& weights) {
  if (weights.signature.rfind("actor_critic(", 0) != 0) {
    return InvalidArgumentError("network signature '" + weights.signature +
                                "' is not an actor_critic");
  }
  nn::ActorCriticOptions options;
  CAMRL_ASSIGN_OR_RETURN(options.action_dims, PositiveField(weights.signature, "actions"));
  CAMRL_ASSIGN_OR_RETURN(options.trunk, TrunkFromSignature(weights.signature));
  const std::string critic = SignatureField(weights.signature, "critic");  // "" = single
  if (!critic.empty() && critic != "twin") {
    return InvalidArgumentError("network signature '" + weights.signature +
                                "': unknown critic '" + critic + "'");
  }
  options.twin_critic = critic == "twin";
  auto net = std::make_unique<nn::ActorCritic>(options, /*seed=*/1);
  CAMRL_RETURN_IF_ERROR(CheckAndApply(weights, net.get()));
  return net;
}

StatusOr<std::unique_ptr<env::Agent>> LoadDqnAgent(const std::string& path, env::EnvKind kind,
                                                   const std::string& network) {
  CAMRL_ASSIGN_OR_RETURN(EvalState e, LoadEvalNetwork(path, "ddqn", network));
  StatusOr<std::unique_ptr<nn::QNetwork>> net = QNetworkFromWeights(e.state.networks[e.network]);
  if (!net.ok()) return net.status().WithContext(path);
  if (env::IsContinuous(kind) || (*net)->options().outputs != env::NumDiscreteActions(kind)) {
    return InvalidArgumentError(path + ": network '" + (*net)->signature() + "' does not fit env " +
                                env::EnvKindName(kind));
  }
  return std::unique_ptr<env::Agent>(
      std::make_unique<QNetworkAgent>(std::move(net).value(), "dqn"));
}

StatusOr<std::unique_ptr<nn::ActorCritic>> LoadDdpgNetwork(const std::string& path, env::EnvKind kind,
                                                            const std::string& network) {
  CAMRL_ASSIGN_OR_RETURN(EvalState e, LoadEvalNetwork(path, "ddpg", network));
  StatusOr<std::unique_ptr<nn::ActorCritic>> net =
      ActorCriticFromWeights(e.state.networks[e.network]);
  if (!net.ok()) return net.status().WithContext(path);
  if (!env::IsContinuous(kind) || (*net)->options().action_dims != env::ContinuousActionDims(kind)) {
    return InvalidArgumentError(path + ": network '" + (*net)->signature() + "' does not fit env " +
                                env::EnvKindName(kind));
  }
  return net;
}

StatusOr<std::unique_ptr<env::Agent>> LoadDdpgAgent(const std::string& path, env::EnvKind kind,
                                                    const std::string& network) {
  CAMRL_ASSIGN_OR_RETURN(std::unique_ptr<nn::ActorCritic> net, LoadDdpgNetwork(path, kind, network));
  return std::unique_ptr<env::Agent>(std::make_unique<ActorCriticAgent>(std::move(net), "ddpg"));
}

}  // namespace camrl::learner
