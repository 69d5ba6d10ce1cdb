#include "common/env/agent.h"

#include <algorithm>

namespace camrl::env {
namespace {

class StayAgent final : public Agent {
 public:
  std::string name() const override { return "stay"; }
  Status Act(const AgentInput& in, Action* actions) override {
    for (int i = 0; i < in.n; ++i) actions[i] = Action::Discrete(0);  // continuous {0,0,0}
    return Status::Ok();
  }
};

class OracleAgent final : public Agent {
 public:
  std::string name() const override { return "oracle"; }
  Status Act(const AgentInput& in, Action* actions) override {
    if (in.states == nullptr) return InvalidArgumentError("the oracle needs the true states");
    for (int i = 0; i < in.n; ++i) {
      const EnvState& s = in.states[i];
      if (IsContinuous(in.kind)) {
        auto toward = [](double delta) { return static_cast<float>(std::clamp(delta / 20.0, -1.0, 1.0)); };
        actions[i] = Action::Continuous(toward(s.fx - s.cx), toward(s.fy - s.cy),
                                        toward(kCcsTargetZoom - s.z));
        continue;
      }
      int best = 0;
      float best_error = StateError(in.kind, NextState(in.kind, s, Action::Discrete(0)));
      for (int a = 1; a < NumDiscreteActions(in.kind); ++a) {
        float e = StateError(in.kind, NextState(in.kind, s, Action::Discrete(a)));
        if (e < best_error) {
          best_error = e;
          best = a;
        }
      }
      actions[i] = Action::Discrete(best);
    }
    return Status::Ok();
  }
};

}  // namespace

std::unique_ptr<Agent> MakeStayAgent() { return std::make_unique<StayAgent>(); }
std::unique_ptr<Agent> MakeOracleAgent() { return std::make_unique<OracleAgent>(); }

void AgentRegistry::Add(const std::string& name, const std::string& help, AgentFactory factory) {
  entries_[name] = Entry{help, std::move(factory)};
}

StatusOr<std::unique_ptr<Agent>> AgentRegistry::Create(const std::string& name,
                                                       const AgentArgs& args) const {
  auto it = entries_.find(name);
  if (it == entries_.end()) {
    std::string known;
    for (const auto& [n, e] : entries_) known += (known.empty() ? "" : ", ") + n;
    return NotFoundError("unknown agent '" + name + "' (known: " + known + ")");
  }
  return it->second.factory(args);
}

std::vector<std::string> AgentRegistry::Names() const {
  std::vector<std::string> names;
  for (const auto& [n, e] : entries_) names.push_back(n);
  return names;
}

std::string AgentRegistry::Help() const {
  std::string out;
  for (const auto& [n, e] : entries_) out += (out.empty() ? "" : "\n") + n + ": " + e.help;
  return out;
}

Status RefuseNetworkArg(const AgentArgs& args, const std::string& agent) {
  if (args.network.empty()) return Status::Ok();
  return InvalidArgumentError("--network picks a network of a dqn or ddpg learner checkpoint; agent '" +
                              agent + "' has none to pick");
}

Status RefuseCheckpointArg(const AgentArgs& args, const std::string& agent) {
  if (args.checkpoint.empty()) return Status::Ok();
  return InvalidArgumentError("agent '" + agent + "' reads no checkpoint; drop --checkpoint, or drop --agent " +
                              "to evaluate what " + args.checkpoint + " holds");
}

StatusOr<CheckpointAgent> AgentRegistry::InspectCheckpoint(const std::string& path) const {
  if (!inspector_) {
    return FailedPreconditionError("this camrl has no learned agents built in to read " + path);
  }
  return inspector_(path, false);
}

StatusOr<CheckpointAgent> AgentRegistry::InspectModel(const std::string& path) const {
  if (!inspector_) {
    return FailedPreconditionError("this camrl has no learned agents built in to read " + path);
  }
  return inspector_(path, true);
}

Status RefuseModelArg(const AgentArgs& args, const std::string& agent) {
  if (args.model.empty()) return Status::Ok();
  return InvalidArgumentError("--model is an exported ONNX model for agent onnx; agent '" + agent +
                              "' does not use one");
}

StatusOr<std::string> AgentRegistry::AgentOfFile(const std::string& checkpoint, const std::string& model,
                                                 bool env_given, EnvKind* kind) const {
  if (!checkpoint.empty() && !model.empty()) {
    return InvalidArgumentError("give --checkpoint (a learner checkpoint) or --model (an exported one), not both");
  }
  const std::string& file = model.empty() ? checkpoint : model;
  CAMRL_ASSIGN_OR_RETURN(CheckpointAgent held, model.empty() ? InspectCheckpoint(file) : InspectModel(file));
  if (env_given && held.kind != *kind) {
    return InvalidArgumentError(file + " holds a " + EnvKindName(held.kind) + " agent; it cannot run on --env " +
                                EnvKindName(*kind));
  }
  *kind = held.kind;
  return held.agent;
}

void AddBuiltinAgents(AgentRegistry* registry) {
  registry->Add("stay", "never moves (the paper's Stay baseline)",
                [](const AgentArgs& args) -> StatusOr<std::unique_ptr<Agent>> {
                  CAMRL_RETURN_IF_ERROR(RefuseNetworkArg(args, "stay"));
                  CAMRL_RETURN_IF_ERROR(RefuseCheckpointArg(args, "stay"));
                  CAMRL_RETURN_IF_ERROR(RefuseModelArg(args, "stay"));
                  return MakeStayAgent();
                });
  registry->Add("oracle", "greedy on the true error (an upper bound; uses the true state)",
                [](const AgentArgs& args) -> StatusOr<std::unique_ptr<Agent>> {
                  CAMRL_RETURN_IF_ERROR(RefuseNetworkArg(args, "oracle"));
                  CAMRL_RETURN_IF_ERROR(RefuseCheckpointArg(args, "oracle"));
                  CAMRL_RETURN_IF_ERROR(RefuseModelArg(args, "oracle"));
                  return MakeOracleAgent();
                });
}

}  // namespace camrl::env
