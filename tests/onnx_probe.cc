// camrl_onnx_probe --checkpoint FILE --model FILE.onnx --data DIR [--frames N]: how closely
// an exported model (camrl export), run by OpenCV DNN, follows camrl's own inference of the
// checkpoint it came from. It records the first N frames (default 500) that the checkpoint's
// greedy agent sees in the evaluation protocol on persons 01-10 of DIR (the model's env,
// episode after episode), runs both networks on them and prints the max |camrl - OpenCV|,
// the output scale (max |camrl|) and, for Q networks, how many greedy actions agree.
// A diagnostic for the export figures in docs/DEPLOY.md, not a test.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "common/data/dataset.h"
#include "common/env/env_data.h"
#include "common/env/evaluate.h"
#include "common/frame.h"
#include "common/nn/checkpoint/checkpoint.h"
#include "common/onnx/onnx_agent.h"
#include "learner/network_agents.h"

namespace {

using namespace camrl;

class RecordingAgent final : public env::Agent {
 public:
  RecordingAgent(env::Agent* inner, std::size_t limit) : inner_(inner), limit_(limit) {}
  std::string name() const override { return inner_->name(); }
  Status Act(const env::AgentInput& in, env::Action* actions) override {
    for (int i = 0; i < in.n && frames.size() < limit_ * kFrameBytes; ++i) {
      frames.insert(frames.end(), in.frames + i * kFrameBytes, in.frames + (i + 1) * kFrameBytes);
    }
    return inner_->Act(in, actions);
  }
  std::vector<std::uint8_t> frames;

 private:
  env::Agent* inner_;
  std::size_t limit_;
};

Status Probe(const std::string& ckpt, const std::string& model, const std::string& dir, int count) {
  CAMRL_ASSIGN_OR_RETURN(std::unique_ptr<onnx_model::OpenCvOnnxNet> cv, onnx_model::OpenCvOnnxNet::Load(model));
  const env::EnvKind kind = cv->info().kind;
  CAMRL_ASSIGN_OR_RETURN(nn::LearnerState state, checkpoint::LoadCheckpointFile(ckpt));
  CAMRL_ASSIGN_OR_RETURN(std::size_t index, learner::SelectEvalNetwork(state, ckpt, ""));
  std::unique_ptr<nn::QNetwork> q;
  std::unique_ptr<nn::ActorCritic> ac;
  std::unique_ptr<env::Agent> agent;
  if (state.algorithm == "ddqn") {
    CAMRL_ASSIGN_OR_RETURN(q, learner::QNetworkFromWeights(state.networks[index]));
    agent = std::make_unique<learner::QNetworkAgent>(q.get(), "dqn");
  } else {
    CAMRL_ASSIGN_OR_RETURN(ac, learner::ActorCriticFromWeights(state.networks[index]));
    agent = std::make_unique<learner::ActorCriticAgent>(ac.get(), "ddpg");
  }
  env::EnvDataOptions prep;
  prep.dcs = kind == env::EnvKind::kDcs;
  prep.ccs = !prep.dcs;
  CAMRL_ASSIGN_OR_RETURN(data::Dataset ds, data::LoadHpid(dir, data::DefaultTrainPersons(), env::LoadOptionsFor(prep)));
  CAMRL_ASSIGN_OR_RETURN(std::shared_ptr<const env::EnvData> data, env::PrepareEnvData(ds, prep));
  RecordingAgent rec(agent.get(), static_cast<std::size_t>(count));
  env::EvalOptions o;
  o.batch = 1;
  o.episodes = (count + env::DefaultEpisodeLength(kind) - 1) / env::DefaultEpisodeLength(kind);
  CAMRL_RETURN_IF_ERROR(env::Evaluate(kind, data, rec, o).status());
  const int n = static_cast<int>(rec.frames.size() / kFrameBytes);
  const int k = cv->outputs();
  std::vector<float> mine(std::size_t(n) * k), theirs;
  if (q) {
    q->Predict(nn::Observations::Frames(rec.frames.data(), n), mine.data());
  } else {
    ac->Act(nn::Observations::Frames(rec.frames.data(), n), mine.data());
  }
  CAMRL_RETURN_IF_ERROR(cv->Forward(rec.frames.data(), n, &theirs));
  double diff = 0, scale = 0;
  int agree = 0;
  for (int i = 0; i < n; ++i) {
    const float* a = mine.data() + std::size_t(i) * k;
    const float* b = theirs.data() + std::size_t(i) * k;
    for (int j = 0; j < k; ++j) {
      diff = std::max(diff, std::fabs(double(a[j]) - double(b[j])));
      scale = std::max(scale, std::fabs(double(a[j])));
    }
    agree += std::max_element(a, a + k) - a == std::max_element(b, b + k) - b;
  }
  std::printf("%s (%s, env %s) vs %s on %d eval frames: max |camrl - OpenCV DNN| %.3g, output scale %.3g, "
              "relative %.3g", ckpt.c_str(), state.networks[index].signature.c_str(), env::EnvKindName(kind),
              model.c_str(), n, diff, scale, scale > 0 ? diff / scale : 0.0);
  if (q) std::printf(", greedy actions agree on %d/%d", agree, n);
  std::printf("\n");
  return Status::Ok();
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"camrl_onnx_probe: an exported model (OpenCV DNN) against camrl's inference of its checkpoint"};
  std::string ckpt, model, dir;
  int frames = 500;
  app.add_option("--checkpoint", ckpt, "learner checkpoint")->required();
  app.add_option("--model", model, "its export (camrl export)")->required();
  app.add_option("--data", dir, "HPID-layout data directory (persons 01-10 are used)")->required();
  app.add_option("--frames", frames, "evaluation frames to compare")->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  const Status s = Probe(ckpt, model, dir, frames);
  if (!s.ok()) {
    std::fprintf(stderr, "camrl_onnx_probe: %s\n", s.message().c_str());
    return 1;
  }
  return 0;
}
