// Writes exported models of random networks (onnx_test_networks.h) for onnx_checker_test.sh:
//   camrl_onnx_fixture DIR  ->  DIR/{dqn,dueling,relu_dropout,ddpg}.onnx and DIR/dqn.ckpt
// (the learner checkpoint of dqn.onnx's network, for exporting through bin/camrl).
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "common/frame.h"
#include "common/nn/checkpoint/checkpoint.h"
#include "common/nn/learner_state.h"
#include "learner/onnx_export.h"
#include "learner/onnx_test_networks.h"

namespace {

using namespace camrl;

int Fail(const std::string& what, const Status& s) {
  std::fprintf(stderr, "camrl_onnx_fixture: %s: %s\n", what.c_str(), s.ToString().c_str());
  return 1;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: camrl_onnx_fixture DIR\n");
    return 2;
  }
  const std::string dir = argv[1];
  std::mt19937_64 rng(7);
  std::vector<std::uint8_t> frames(16 * kFrameBytes);
  for (auto& v : frames) v = static_cast<std::uint8_t>(rng());
  using nn::Activation;
  using nn::Regularization;
  const std::uint8_t* f = frames.data();
  struct QCase {
    const char* name;
    int outputs;
    bool dueling;
    Activation act;
    Regularization reg;
  };
  for (const QCase& c : {QCase{"dqn", 5, false, Activation::kElu, Regularization::kBatchNorm},
                         QCase{"dueling", 7, true, Activation::kElu, Regularization::kBatchNorm},
                         QCase{"relu_dropout", 5, false, Activation::kRelu, Regularization::kDropout}}) {
    auto net = learner::testing::RandomQNetwork(c.outputs, c.dueling, c.act, c.reg, 11, f, 16);
    auto model = learner::BuildQNetworkModel(*net);
    if (!model.ok()) return Fail(c.name, model.status());
    Status s = (*model)->WriteFile(dir + "/" + c.name + ".onnx");
    if (!s.ok()) return Fail(c.name, s);
    if (std::string(c.name) == "dqn") {
      nn::LearnerState state;
      state.algorithm = "ddqn";
      state.networks.push_back(nn::CaptureWeights(*net, "online"));
      s = checkpoint::SaveCheckpointFile(dir + "/dqn.ckpt", state);
      if (!s.ok()) return Fail("dqn.ckpt", s);
    }
  }
  auto actor = learner::testing::RandomActorCritic(Activation::kElu, Regularization::kBatchNorm, 12, f, 16);
  auto model = learner::BuildActorModel(*actor);
  if (!model.ok()) return Fail("ddpg", model.status());
  Status s = (*model)->WriteFile(dir + "/ddpg.onnx");
  if (!s.ok()) return Fail("ddpg", s);
  std::printf("camrl_onnx_fixture: wrote dqn, dueling, relu_dropout, ddpg .onnx and dqn.ckpt into %s\n",
              dir.c_str());
  return 0;
}
