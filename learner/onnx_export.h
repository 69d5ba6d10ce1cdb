// `camrl export`: the greedy policy of a learner checkpoint as an ONNX model, for runtimes
// camrl did not write (OpenCV DNN, ONNX Runtime). The file's contract (input "frames"
// [N,64,64,3] float 0..255 BGR NHWC; output "q_values" or "action"; metadata) is in
// common/onnx/onnx_model.h and docs/DEPLOY.md.
//
// The graph is the inference-mode network: the mean subtraction and the NHWC -> NCHW
// transpose first, then per conv block Conv (batch norm folded into its kernel and bias with
// the running statistics) -> Elu|Relu -> MaxPool 2x2 (dropout is the identity at inference),
// Flatten (the FC 128 kernel's rows permuted from camrl's (h, w, c) order to ONNX's (c, h,
// w)), Gemm layers, and the head: Gemm to Q values; dueling: value and advantage Gemms and
// Q = V + (A - mean(A)), the mean a Gemm (see BuildQNetworkModel for why); DDPG: the actor's
// Gemm -> Tanh. The critic is not exported. Every operator is one OpenCV 4.6 imports with a
// free batch size.
#ifndef CAMRL_LEARNER_ONNX_EXPORT_H_
#define CAMRL_LEARNER_ONNX_EXPORT_H_

#include <cstddef>
#include <map>
#include <memory>
#include <string>

#include "common/env/env.h"
#include "common/nn/network.h"
#include "common/onnx/onnx_model.h"
#include "common/status.h"

namespace camrl::learner {

// The env a network acts in, from its outputs: a Q network with 5 outputs is a DCS agent, 7
// a CCS one; an actor with 3 action dims a ccs-cont one. InvalidArgument otherwise (e.g.
// the pose regressor's 2 outputs).
StatusOr<env::EnvKind> EnvKindOfQNetwork(const nn::QNetwork& net);
StatusOr<env::EnvKind> EnvKindOfActor(const nn::ActorCritic& net);

// The model of `net`, with the network's own metadata (env, algorithm, signature, input
// layout and mean, output, action names, camrl version); callers add the checkpoint's.
StatusOr<std::unique_ptr<onnx_model::OnnxModelBuilder>> BuildQNetworkModel(const nn::QNetwork& net);
StatusOr<std::unique_ptr<onnx_model::OnnxModelBuilder>> BuildActorModel(const nn::ActorCritic& net);

struct ExportSummary {
  std::string algorithm;   // "ddqn" | "ddpg"
  std::string role;        // the network exported: "online", "target", "ema"
  std::string signature;
  env::EnvKind kind = env::EnvKind::kDcs;
  std::string output;      // "q_values" | "action"
  std::size_t bytes = 0;   // of the file written
  std::map<std::string, std::string> metadata;  // everything written to metadata_props
};

// Loads the checkpoint, picks the network as `camrl eval` does (`network` empty: the one the
// checkpoint names for evaluation; else online | target | ema), builds its model with the
// checkpoint's metadata (role, learner step, env steps and, when the checkpoint carries
// them, the figures of the evaluation that wrote it) and writes it to `out`. Errors are one
// line: unreadable checkpoint, an algorithm with no greedy policy to export (pose: its
// network regresses a pose, the control rule is outside it), an unknown network, a network
// that fits no env, or an output path that cannot be written.
StatusOr<ExportSummary> ExportCheckpointToOnnx(const std::string& checkpoint, const std::string& network,
                                               const std::string& out);

}  // namespace camrl::learner

#endif  // CAMRL_LEARNER_ONNX_EXPORT_H_
