// Test helper of the ONNX exporter: networks whose every exported number matters. A fresh
// network has zero biases, unit BN gammas, zero betas and BN statistics (0, 1), and a DDPG
// actor whose last layer is N(0, 0.001), so an export that dropped the biases or the batch
// norm, or got a sign wrong, could still match it. These get random biases, gammas of both
// signs (a negative gamma flips which element a max pool picks), betas, and running
// statistics taken from `frames` (a training pass with momentum 0 stores that batch's
// statistics), and an actor output layer wide enough to reach tanh's saturation.
#ifndef CAMRL_LEARNER_ONNX_TEST_NETWORKS_H_
#define CAMRL_LEARNER_ONNX_TEST_NETWORKS_H_

#include <cstdint>
#include <memory>
#include <string>

#include "common/nn/network.h"
#include "common/nn/params.h"
#include "common/nn/tensor.h"

namespace camrl::learner::testing {

inline bool EndsWith(const std::string& s, const std::string& tail) {
  return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}

inline void RandomizeParams(nn::ParamSet* params, nn::Rng* rng) {
  for (const nn::TensorInfo& t : params->tensors()) {
    float* v = params->data(t.offset);
    for (std::size_t i = 0; i < t.size; ++i) {
      if (EndsWith(t.name, "_bn/gamma")) {
        const float g = rng->Uniform(0.5f, 1.5f);
        v[i] = rng->Uniform(0.f, 1.f) < 0.25f ? -g : g;
      } else if (EndsWith(t.name, "_bn/beta")) {
        v[i] = rng->Uniform(-0.5f, 0.5f);
      } else if (EndsWith(t.name, "/bias")) {
        v[i] = rng->Uniform(-0.2f, 0.2f);
      } else if (t.name == "actor_out/kernel") {
        v[i] = rng->Uniform(-0.6f, 0.6f);
      }
    }
  }
}

inline nn::TrunkOptions TestTrunk(nn::Activation act, nn::Regularization reg) {
  nn::TrunkOptions t;
  t.activation = act;
  t.regularization = reg;
  t.bn_momentum = 0.f;  // the training pass below stores its batch statistics as they are
  return t;
}

// `n` uint8 frames (kFrameBytes each) set the BN statistics.
inline std::unique_ptr<nn::QNetwork> RandomQNetwork(int outputs, bool dueling, nn::Activation act,
                                                    nn::Regularization reg, std::uint64_t seed,
                                                    const std::uint8_t* frames, int n) {
  nn::QNetworkOptions o;
  o.outputs = outputs;
  o.dueling = dueling;
  o.trunk = TestTrunk(act, reg);
  auto net = std::make_unique<nn::QNetwork>(o, seed);
  nn::Rng rng(seed + 1000);
  RandomizeParams(&net->params(), &rng);
  net->Forward(nn::Observations::Frames(frames, n), nn::Mode::kTrain, &rng);
  return net;
}

inline std::unique_ptr<nn::ActorCritic> RandomActorCritic(nn::Activation act, nn::Regularization reg,
                                                          std::uint64_t seed, const std::uint8_t* frames,
                                                          int n) {
  nn::ActorCriticOptions o;
  o.trunk = TestTrunk(act, reg);
  auto net = std::make_unique<nn::ActorCritic>(o, seed);
  nn::Rng rng(seed + 1000);
  RandomizeParams(&net->params(), &rng);
  net->ForwardTrunk(nn::Observations::Frames(frames, n), nn::Mode::kTrain, &rng);
  return net;
}

}  // namespace camrl::learner::testing

#endif  // CAMRL_LEARNER_ONNX_TEST_NETWORKS_H_
