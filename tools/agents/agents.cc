// Every agent the tools can name. Beside the built-in "stay" and "oracle": "dqn" and "ddpg"
// read the learner checkpoint named by --checkpoint; "pose-regression" a `camrl train-pose`
// one; "onnx" runs the model of `camrl export` named by --model with OpenCV DNN.
#include "tools/agents/agents.h"

#include <cstdlib>

#include "common/nn/checkpoint/checkpoint.h"
#include "common/onnx/onnx_agent.h"
#include "learner/network_agents.h"
#include "learner/pose_training.h"

namespace camrl::agents {
namespace {

using env::AgentArgs;
using env::CheckpointAgent;
using env::EnvKind;
using env::Agent;
using env::NumDiscreteActions;
using env::RefuseModelArg;
using env::RefuseNetworkArg;

StatusOr<std::string> CheckpointArg(const AgentArgs& args, const char* agent) {
  CAMRL_RETURN_IF_ERROR(RefuseModelArg(args, agent));
  if (args.checkpoint.empty()) {
    return InvalidArgumentError(std::string("agent ") + agent +
                                " needs --checkpoint FILE (a run's best.ckpt or ckpt-<step>.pb)");
  }
  return args.checkpoint;
}

// A DDQN checkpoint's kind follows from its action count: DCS has 5 actions, CCS 7.
StatusOr<CheckpointAgent> InspectCheckpoint(const std::string& path, bool exported_model) {
  if (exported_model) {
    CAMRL_ASSIGN_OR_RETURN(onnx_model::OnnxModelInfo info, onnx_model::ReadOnnxModelInfo(path));
    return CheckpointAgent{"onnx", info.kind};
  }
  CAMRL_ASSIGN_OR_RETURN(nn::LearnerState state, checkpoint::LoadCheckpointFile(path));
  if (state.algorithm == "pose") return CheckpointAgent{"pose-regression", EnvKind::kDcs};
  if (state.algorithm == "ddpg") return CheckpointAgent{"ddpg", EnvKind::kCcsCont};
  if (state.algorithm != "ddqn" || state.networks.empty()) {
    return InvalidArgumentError(path + ": a '" + state.algorithm + "' checkpoint with " +
                                std::to_string(state.networks.size()) + " networks; no agent reads it");
  }
  const std::string& signature = state.networks.front().signature;
  const std::string key = "outputs=";
  std::size_t at = signature.find(key);
  int outputs = at == std::string::npos ? 0 : std::atoi(signature.c_str() + at + key.size());
  for (EnvKind kind : {EnvKind::kDcs, EnvKind::kCcs}) {
    if (outputs == NumDiscreteActions(kind)) return CheckpointAgent{"dqn", kind};
  }
  return InvalidArgumentError(path + ": network '" + signature + "' has " + std::to_string(outputs) +
                              " actions; dcs has " + std::to_string(NumDiscreteActions(EnvKind::kDcs)) +
                              ", ccs " + std::to_string(NumDiscreteActions(EnvKind::kCcs)));
}

}  // namespace

void AddAllAgents(env::AgentRegistry* registry) {
  env::AddBuiltinAgents(registry);
  registry->SetCheckpointInspector(InspectCheckpoint);
  registry->Add("dqn", "greedy Double-DQN network from --checkpoint (dcs, ccs)",
                [](const AgentArgs& args) -> StatusOr<std::unique_ptr<Agent>> {
                  CAMRL_ASSIGN_OR_RETURN(std::string path, CheckpointArg(args, "dqn"));
                  return learner::LoadDqnAgent(path, args.kind, args.network);
                });
  registry->Add("ddpg", "deterministic DDPG actor from --checkpoint (ccs-cont)",
                [](const AgentArgs& args) -> StatusOr<std::unique_ptr<Agent>> {
                  CAMRL_ASSIGN_OR_RETURN(std::string path, CheckpointArg(args, "ddpg"));
                  return learner::LoadDdpgAgent(path, args.kind, args.network);
                });
  registry->Add("pose-regression",
                "pose CNN from --checkpoint (camrl train-pose) + one grid step toward frontal (dcs)",
                [](const AgentArgs& args) -> StatusOr<std::unique_ptr<Agent>> {
                  CAMRL_ASSIGN_OR_RETURN(std::string path, CheckpointArg(args, "pose-regression"));
                  CAMRL_RETURN_IF_ERROR(RefuseNetworkArg(args, "pose-regression"));
                  return learner::LoadPoseRegressionAgent(path, args.kind);
                });
  registry->Add("onnx",
                "exported model (camrl export) from --model, run by OpenCV DNN (dcs, ccs, ccs-cont: --env "
                "must be its env)",
                [](const AgentArgs& args) -> StatusOr<std::unique_ptr<Agent>> {
                  if (args.model.empty()) {
                    return InvalidArgumentError("agent onnx needs --model FILE (written by camrl export)");
                  }
                  if (!args.checkpoint.empty()) {
                    return InvalidArgumentError("agent onnx reads --model, not --checkpoint (export it with "
                                                "camrl export, or use --agent dqn|ddpg)");
                  }
                  if (!args.network.empty()) {
                    return InvalidArgumentError("--network picks a network of a learner checkpoint; pass it to "
                                                "camrl export instead (agent onnx has one network)");
                  }
                  return onnx_model::LoadOnnxAgent(args.model, args.kind);
                });
}

}  // namespace camrl::agents
