// The pose-regression baseline of the paper (Table 4, "Pose regression"):
//
//   TrainPoseRegressor   supervised training of nn::PoseRegressor (the shared CNN with two
//                        linear outputs) on the DCS face crops: every subject's 7 tilts x 13
//                        pans grid, labels = the pose in degrees; shuffled mini-batches.
//   PoseControlAction    the controller: one DCS grid step toward the frontal pose (rule below).
//   PoseRegressionAgent  env::Agent = regressor prediction on the current crop + the rule;
//                        `camrl eval --env dcs --agent pose-regression --checkpoint FILE`.
//
// Thread safety: none of these share state; an agent is used by one thread at a time.
#ifndef CAMRL_LEARNER_POSE_TRAINING_H_
#define CAMRL_LEARNER_POSE_TRAINING_H_

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "common/env/agent.h"
#include "common/env/env_data.h"
#include "common/nn/network.h"
#include "common/nn/pose_regressor.h"
#include "common/status.h"

namespace camrl::learner {

// The supervised set: n crops (uint8 frames, n * kFrameBytes) and their (tilt, pan) degrees.
struct PoseSamples {
  std::vector<std::uint8_t> frames;
  std::vector<float> tilt_pan;  // [n x 2]
  int n = 0;
};
// Every DCS crop of every subject of `data` (7 * 13 per subject).
// FailedPrecondition when `data` has no DCS faces.
StatusOr<PoseSamples> DcsPoseSamples(const env::EnvData& data);

// The regressor camrl train-pose builds: the paper's CNN (default trunk) with Adam lr 1e-3.
// Measured on HPID persons 1-8 -> 9-10 (camrl eval, 500 episodes, 100 epochs): Adam 1e-3
// gave train 0.03/0.18, held-out 8.79/18.33 deg (tilt/pan); RMSProp 1e-4 (the paper's DQN
// optimiser) gave 1.77/6.15 and 15.93/34.89, still far from converged on the train crops.
nn::PoseRegressorOptions DefaultPoseRegressorOptions(std::uint64_t seed);

// The optimiser is the regressor's (nn::PoseRegressorOptions::optimizer).
struct PoseTrainOptions {
  int epochs = 100;  // ~35 s on one core for persons 1-8 (1456 crops)
  int batch = 32;
  std::uint64_t seed = 1;  // shuffling
};

struct PoseEpochStats {
  int epoch = 0;         // 1-based
  float loss = 0;        // mean training MSE over the epoch's batches (targets deg / 90)
  float mae_tilt = 0;    // inference-mode mean absolute error on the whole set, degrees
  float mae_pan = 0;
};

// Trains `regressor` for options.epochs epochs over `samples` (each epoch a fresh shuffle,
// the last partial batch included), calling `progress` after each epoch. InvalidArgument on
// an empty set or non-positive epochs/batch.
StatusOr<std::vector<PoseEpochStats>> TrainPoseRegressor(
    const PoseSamples& samples, const PoseTrainOptions& options, nn::PoseRegressor* regressor,
    const std::function<void(const PoseEpochStats&)>& progress = nullptr);

// Inference-mode mean absolute errors (degrees) of `regressor` on `samples`.
void PoseMae(const PoseSamples& samples, nn::PoseRegressor* regressor, float* mae_tilt,
             float* mae_pan);

// THE CONTROL RULE. The predicted (tilt, pan) is snapped to the nearest DCS grid value
// (env::kDcsTilts / kDcsPans; ties toward the value nearer 0); equivalently, a prediction is
// "off" on an axis when it is more than half the grid spacing around it away from 0
// (tilt: |t| > 7.5 deg, since the grid spacing next to 0 is 15; pan: |p| > 7.5 deg).
//   snapped tilt != 0  -> move tilt one grid step toward 0 (kDcsTiltDown if > 0, else Up)
//   else pan != 0      -> move pan one grid step toward 0 (kDcsPanDown if > 0, else Up)
//   else               -> kDcsStay
// Tilt goes first, as the paper's controller corrects the axis with the coarser grid first.
env::DcsAction PoseControlAction(float predicted_tilt, float predicted_pan);

class PoseRegressionAgent final : public env::Agent {
 public:
  // Owns `net` (a QNetwork with 2 outputs predicting degrees / degrees_scale).
  PoseRegressionAgent(std::unique_ptr<nn::QNetwork> net, float degrees_scale);
  std::string name() const override { return "pose-regression"; }
  // InvalidArgument unless input.kind is dcs and frames or tensors are given.
  Status Act(const env::AgentInput& input, env::Action* actions) override;

 private:
  std::unique_ptr<nn::QNetwork> net_;
  float degrees_scale_;
  std::vector<float> pred_;
};

// Loads a `camrl train-pose` checkpoint (algorithm "pose"). Errors name the file.
StatusOr<std::unique_ptr<env::Agent>> LoadPoseRegressionAgent(const std::string& path,
                                                              env::EnvKind kind);

}  // namespace camrl::learner

#endif  // CAMRL_LEARNER_POSE_TRAINING_H_
