#include "learner/pose_training.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numeric>
#include <random>

#include "common/frame.h"
#include "common/nn/checkpoint/checkpoint.h"
#include "learner/network_agents.h"

namespace camrl::learner {
namespace {

constexpr int kPredictChunk = 64;

// The grid value nearest to v; on a tie the one nearer 0.
int Snap(const int* grid, int n, float v) {
  int best = grid[0];
  for (int i = 1; i < n; ++i) {
    const float d = std::fabs(grid[i] - v), db = std::fabs(best - v);
    if (d < db || (d == db && std::abs(grid[i]) < std::abs(best))) best = grid[i];
  }
  return best;
}

}  // namespace

nn::PoseRegressorOptions DefaultPoseRegressorOptions(std::uint64_t seed) {
  nn::PoseRegressorOptions o;
  o.optimizer.kind = nn::OptimizerKind::kAdam;
  o.optimizer.learning_rate = 1e-3f;
  o.seed = seed;
  return o;
}

StatusOr<PoseSamples> DcsPoseSamples(const env::EnvData& data) {
  if (!data.has_dcs || data.subjects.empty()) {
    return FailedPreconditionError("pose samples need DCS face crops (no subjects with faces)");
  }
  PoseSamples s;
  for (const env::EnvSubject& subject : data.subjects) {
    for (int t = 0; t < env::kDcsNumTilts; ++t) {
      for (int p = 0; p < env::kDcsNumPans; ++p) {
        const std::uint8_t* face = subject.Face(t, p);
        s.frames.insert(s.frames.end(), face, face + kFrameBytes);
        s.tilt_pan.push_back(static_cast<float>(env::kDcsTilts[t]));
        s.tilt_pan.push_back(static_cast<float>(env::kDcsPans[p]));
        ++s.n;
      }
    }
  }
  return s;
}

void PoseMae(const PoseSamples& samples, nn::PoseRegressor* regressor, float* mae_tilt,
             float* mae_pan) {
  double et = 0, ep = 0;
  std::vector<float> pred(2 * kPredictChunk);
  for (int i = 0; i < samples.n; i += kPredictChunk) {
    const int m = std::min(kPredictChunk, samples.n - i);
    regressor->Predict(
        nn::Observations::Frames(samples.frames.data() + std::size_t(i) * kFrameBytes, m),
        pred.data());
    for (int j = 0; j < m; ++j) {
      et += std::fabs(pred[2 * j] - samples.tilt_pan[2 * (i + j)]);
      ep += std::fabs(pred[2 * j + 1] - samples.tilt_pan[2 * (i + j) + 1]);
    }
  }
  *mae_tilt = samples.n > 0 ? static_cast<float>(et / samples.n) : 0.f;
  *mae_pan = samples.n > 0 ? static_cast<float>(ep / samples.n) : 0.f;
}

StatusOr<std::vector<PoseEpochStats>> TrainPoseRegressor(
    const PoseSamples& samples, const PoseTrainOptions& options, nn::PoseRegressor* regressor,
    const std::function<void(const PoseEpochStats&)>& progress) {
  if (samples.n <= 0) return InvalidArgumentError("pose training: no samples");
  if (options.epochs <= 0) return InvalidArgumentError("pose training: --epochs must be > 0");
  if (options.batch <= 0) return InvalidArgumentError("pose training: batch must be > 0");
  std::mt19937_64 shuffle_rng(options.seed * 0x2545F4914F6CDD1DULL + 7);
  std::vector<int> order(samples.n);
  std::iota(order.begin(), order.end(), 0);
  std::vector<std::uint8_t> frames(std::size_t(options.batch) * kFrameBytes);
  std::vector<float> labels(2 * std::size_t(options.batch));
  std::vector<PoseEpochStats> history;
  for (int epoch = 1; epoch <= options.epochs; ++epoch) {
    std::shuffle(order.begin(), order.end(), shuffle_rng);
    double loss_sum = 0;
    int batches = 0;
    for (int i = 0; i < samples.n; i += options.batch) {
      const int m = std::min(options.batch, samples.n - i);
      for (int j = 0; j < m; ++j) {
        const int k = order[i + j];
        std::memcpy(frames.data() + std::size_t(j) * kFrameBytes,
                    samples.frames.data() + std::size_t(k) * kFrameBytes, kFrameBytes);
        labels[2 * j] = samples.tilt_pan[2 * k];
        labels[2 * j + 1] = samples.tilt_pan[2 * k + 1];
      }
      loss_sum += regressor->Step(nn::Observations::Frames(frames.data(), m), labels.data());
      ++batches;
    }
    PoseEpochStats stats;
    stats.epoch = epoch;
    stats.loss = static_cast<float>(loss_sum / batches);
    PoseMae(samples, regressor, &stats.mae_tilt, &stats.mae_pan);
    if (!std::isfinite(stats.loss)) {
      return InternalError("pose training diverged at epoch " + std::to_string(epoch) +
                           " (loss is not finite)");
    }
    history.push_back(stats);
    if (progress) progress(stats);
  }
  return history;
}

env::DcsAction PoseControlAction(float predicted_tilt, float predicted_pan) {
  const int tilt = Snap(env::kDcsTilts, env::kDcsNumTilts, predicted_tilt);
  if (tilt > 0) return env::kDcsTiltDown;
  if (tilt < 0) return env::kDcsTiltUp;
  const int pan = Snap(env::kDcsPans, env::kDcsNumPans, predicted_pan);
  if (pan > 0) return env::kDcsPanDown;
  if (pan < 0) return env::kDcsPanUp;
  return env::kDcsStay;
}

PoseRegressionAgent::PoseRegressionAgent(std::unique_ptr<nn::QNetwork> net, float degrees_scale)
    : net_(std::move(net)), degrees_scale_(degrees_scale) {}

Status PoseRegressionAgent::Act(const env::AgentInput& input, env::Action* actions) {
  if (input.kind != env::EnvKind::kDcs) {
    return InvalidArgumentError("agent pose-regression works on --env dcs only");
  }
  if (input.n <= 0) return Status::Ok();
  if (input.frames == nullptr && input.tensors == nullptr) {
    return InvalidArgumentError("agent pose-regression needs frames or tensors");
  }
  const nn::Observations obs = input.frames != nullptr
                                   ? nn::Observations::Frames(input.frames, input.n)
                                   : nn::Observations::Tensors(input.tensors, input.n);
  pred_.resize(2 * std::size_t(input.n));
  net_->Predict(obs, pred_.data());
  for (int i = 0; i < input.n; ++i) {
    actions[i] = env::Action::Discrete(PoseControlAction(pred_[2 * i] * degrees_scale_,
                                                         pred_[2 * i + 1] * degrees_scale_));
  }
  return Status::Ok();
}

StatusOr<std::unique_ptr<env::Agent>> LoadPoseRegressionAgent(const std::string& path,
                                                              env::EnvKind kind) {
  if (kind != env::EnvKind::kDcs) {
    return InvalidArgumentError("agent pose-regression works on --env dcs only");
  }
  CAMRL_ASSIGN_OR_RETURN(nn::LearnerState state, checkpoint::LoadCheckpointFile(path));
  if (state.algorithm != "pose" || state.networks.empty()) {
    return InvalidArgumentError("checkpoint " + path + ": algorithm is \"" + state.algorithm +
                                "\", agent pose-regression needs a `camrl train-pose` checkpoint");
  }
  StatusOr<std::unique_ptr<nn::QNetwork>> net = QNetworkFromWeights(state.networks[0]);
  if (!net.ok()) return net.status().WithContext("checkpoint " + path);
  if ((*net)->options().outputs != 2) {
    return InvalidArgumentError("checkpoint " + path + ": the network has " +
                                std::to_string((*net)->options().outputs) +
                                " outputs, a pose regressor has 2");
  }
  const float scale = nn::PoseRegressorOptions{}.degrees_scale;
  return std::unique_ptr<env::Agent>(
      std::make_unique<PoseRegressionAgent>(std::move(net).value(), scale));
}

}  // namespace camrl::learner
