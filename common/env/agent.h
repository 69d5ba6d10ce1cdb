// An agent maps a batch of observations to a batch of actions. The evaluation protocol and
// the actors call agents through this interface only, so a learned agent (a network from
// the NN code) plugs in without camrl_env depending on it.
#ifndef CAMRL_COMMON_ENV_AGENT_H_
#define CAMRL_COMMON_ENV_AGENT_H_

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "common/env/env.h"
#include "common/status.h"

namespace camrl::env {

// A batch of n observations, entry i of every array for episode i.
struct AgentInput {
  EnvKind kind = EnvKind::kDcs;
  int n = 0;
  const float* tensors = nullptr;       // n * kFrameBytes, mean-subtracted (network input)
  const std::uint8_t* frames = nullptr; // n * kFrameBytes, uint8 BGR HWC
  const EnvState* states = nullptr;     // n true states (only the oracle may look)
};

class Agent {
 public:
  virtual ~Agent() = default;
  virtual std::string name() const = 0;
  // Writes input.n actions. A non-OK status (e.g. a network failure) ends the evaluation.
  virtual Status Act(const AgentInput& input, Action* actions) = 0;
};

// Never moves (the paper's "Stay" baseline).
std::unique_ptr<Agent> MakeStayAgent();
// Reads the true state: discrete kinds take the action whose next state has the least
// error (stay on ties); ccs-cont moves proportionally straight to the target (a = delta/20,
// clamped to [-1, 1]). An upper bound and a check of the geometry.
std::unique_ptr<Agent> MakeOracleAgent();

// What `camrl eval --agent NAME ...` passes to a factory.
struct AgentArgs {
  EnvKind kind = EnvKind::kDcs;
  std::string checkpoint;  // --checkpoint PATH (empty when not given)
  std::string network;     // --network ROLE of a learner checkpoint (empty: the one it names)
  std::string model;       // --model PATH of an exported ONNX model (empty when not given)
  std::uint64_t seed = 0;  // --seed
};
// For the factory of an agent that loads no learner checkpoint: InvalidArgument when
// args.network (`--network`) is set, since `agent` has no network to pick.
Status RefuseNetworkArg(const AgentArgs& args, const std::string& agent);
// For the factory of an agent that reads no file: InvalidArgument when args.checkpoint
// (`--checkpoint`) is set, so a checkpoint is never silently left unused.
Status RefuseCheckpointArg(const AgentArgs& args, const std::string& agent);
// For the factory of every agent but "onnx": InvalidArgument when args.model (`--model`) is
// set, so a model given to the wrong agent is not silently ignored.
Status RefuseModelArg(const AgentArgs& args, const std::string& agent);
using AgentFactory = std::function<StatusOr<std::unique_ptr<Agent>>(const AgentArgs&)>;

// What a checkpoint file holds, as far as choosing its agent goes: the registry name of the
// agent that reads it and the env kind it was trained on.
struct CheckpointAgent {
  std::string agent;
  EnvKind kind = EnvKind::kDcs;
};
// `exported_model`: the file is an exported model (--model) rather than a learner checkpoint.
using CheckpointInspector =
    std::function<StatusOr<CheckpointAgent>(const std::string& path, bool exported_model)>;

// The agents a command offers, by name. Not a global: a command builds its own.
class AgentRegistry {
 public:
  // A later Add of the same name replaces the earlier one.
  void Add(const std::string& name, const std::string& help, AgentFactory factory);
  // NotFound naming the known agents when `name` is not registered.
  StatusOr<std::unique_ptr<Agent>> Create(const std::string& name, const AgentArgs& args) const;
  std::vector<std::string> Names() const;
  // "stay: never moves\noracle: ..." for --help.
  std::string Help() const;

  // Set by the component that registers the learned agents.
  void SetCheckpointInspector(CheckpointInspector inspector) { inspector_ = std::move(inspector); }
  // The agent and env kind of the checkpoint at `path`, so that a command given only
  // --checkpoint runs what the file holds. Unimplemented when no learned agents are built in.
  StatusOr<CheckpointAgent> InspectCheckpoint(const std::string& path) const;
  // The same for an exported model (--model): the agent that runs it and its env kind.
  StatusOr<CheckpointAgent> InspectModel(const std::string& path) const;
  // For a command given a --checkpoint or a --model (not both) and no --agent: the agent the
  // file holds, with *kind set to its env. When `env_given` (--env named *kind), a file of
  // another env is refused rather than run elsewhere.
  StatusOr<std::string> AgentOfFile(const std::string& checkpoint, const std::string& model, bool env_given,
                                    EnvKind* kind) const;

 private:
  struct Entry {
    std::string help;
    AgentFactory factory;
  };
  std::map<std::string, Entry> entries_;
  CheckpointInspector inspector_;
};

// Adds "stay" and "oracle".
void AddBuiltinAgents(AgentRegistry* registry);


}  // namespace camrl::env

#endif  // CAMRL_COMMON_ENV_AGENT_H_
