// Plain-struct snapshot of a learner, everything a checkpoint holds. The checkpoint
// library (common/nn/checkpoint) converts it to and from the protobuf message; the NN
// library itself knows nothing of protobuf.
#ifndef CAMRL_COMMON_NN_LEARNER_STATE_H_
#define CAMRL_COMMON_NN_LEARNER_STATE_H_

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "common/nn/network.h"
#include "common/nn/optimizer.h"
#include "common/status.h"

namespace camrl::nn {

struct TensorValue {
  std::string name;
  std::vector<int> shape;
  std::vector<float> data;
};

// One network's weights: what the learner broadcasts and what a checkpoint stores per net.
struct NetworkWeights {
  std::string role;        // "online", "target", ...
  std::string signature;   // Network::signature()
  std::vector<TensorValue> params;
  std::vector<TensorValue> buffers;  // batch-norm running statistics
};

struct LearnerState {
  std::string algorithm;                      // "ddqn" | "ddpg" | "pose"
  std::vector<NetworkWeights> networks;       // e.g. online + target
  std::vector<OptimizerState> optimizers;     // in the learner's order
  std::int64_t learner_step = 0;              // updates done
  std::int64_t env_steps = 0;                 // filled by the caller (learner service)
  std::string rng_state;                      // Rng::State()
  std::map<std::string, std::string> extra;   // caller's state: exploration, best eval...
};

// Captures a network's tensors.
NetworkWeights CaptureWeights(const Network& net, const std::string& role);
// Writes captured tensors into `net`. Fails (net unchanged) with a message naming the
// mismatch: signature, a missing/extra tensor, or a shape.
Status ApplyWeights(const NetworkWeights& weights, Network* net);

// Checks the algorithm name and the number of networks / optimizers.
Status CheckLearnerState(const LearnerState& state, const char* algorithm,
                         std::size_t networks, std::size_t optimizers);

}  // namespace camrl::nn

#endif  // CAMRL_COMMON_NN_LEARNER_STATE_H_
