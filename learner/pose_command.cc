// `camrl train-pose`: trains the pose-regression baseline (learner/pose_training.h) on the
// DCS face crops of the given persons and writes its checkpoint for
// `camrl eval --env dcs --agent pose-regression --checkpoint FILE`.
#include <chrono>
#include <cstdio>
#include <memory>
#include <string>

#include "common/cli/commands.h"
#include "common/cli/progress.h"
#include "common/data/dataset.h"
#include "common/env/env_data.h"
#include "common/nn/checkpoint/checkpoint.h"
#include "learner/pose_training.h"

namespace camrl::cli {
namespace {

struct TrainPoseArgs {
  std::string data;
  std::string persons = "01-10";
  std::string out;
  std::string optimizer = "adam";
  float lr = 1e-3f;
  learner::PoseTrainOptions options;
};

Status RunTrainPose(const TrainPoseArgs& args) {
  auto persons = data::ParsePersonList(args.persons);
  if (!persons.ok()) return persons.status().WithContext("--persons");
  const learner::PoseTrainOptions& options = args.options;
  nn::PoseRegressorOptions reg_options = learner::DefaultPoseRegressorOptions(options.seed);
  if (args.optimizer == "rmsprop") {
    reg_options.optimizer.kind = nn::OptimizerKind::kRmsProp;
  } else if (args.optimizer == "adam") {
    reg_options.optimizer.kind = nn::OptimizerKind::kAdam;
  } else {
    return InvalidArgumentError("--optimizer must be rmsprop or adam, got '" + args.optimizer + "'");
  }
  if (!(args.lr > 0)) return InvalidArgumentError("--lr must be > 0");
  reg_options.optimizer.learning_rate = args.lr;

  data::LoadOptions load;
  load.faces = true;
  load.scenes = data::ScenePoses::kNone;
  CAMRL_ASSIGN_OR_RETURN(data::Dataset dataset, data::LoadHpid(args.data, *persons, load));
  env::EnvDataOptions prep;
  prep.dcs = true;
  prep.ccs = false;
  CAMRL_ASSIGN_OR_RETURN(std::shared_ptr<const env::EnvData> env_data,
                         env::PrepareEnvData(dataset, prep));
  CAMRL_ASSIGN_OR_RETURN(learner::PoseSamples samples, learner::DcsPoseSamples(*env_data));
  std::printf("train-pose: persons %s, %zu subjects, %d crops, %d epochs, batch %d, %s lr %g\n",
              data::FormatPersonList(env_data->persons).c_str(), env_data->subjects.size(),
              samples.n, options.epochs, options.batch, args.optimizer.c_str(), args.lr);
  std::fflush(stdout);

  nn::PoseRegressor regressor(reg_options);
  const auto start = std::chrono::steady_clock::now();
  auto progress = [&](const learner::PoseEpochStats& s) {
    const double sec =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::printf("epoch %3d/%d  loss %.5f  train MAE tilt %.2f pan %.2f deg  (%.1f s, ETA %s)\n", s.epoch,
                options.epochs, s.loss, s.mae_tilt, s.mae_pan, sec,
                FormatSeconds(EtaSeconds(s.epoch, options.epochs, sec)).c_str());
    std::fflush(stdout);
  };
  CAMRL_RETURN_IF_ERROR(
      learner::TrainPoseRegressor(samples, options, &regressor, progress).status());
  CAMRL_RETURN_IF_ERROR(checkpoint::SaveCheckpointFile(args.out, regressor.Snapshot()));
  std::printf("wrote %s\n", args.out.c_str());
  return Status::Ok();
}

}  // namespace

void AddTrainPoseCommand(CLI::App& app) {
  auto args = std::make_shared<TrainPoseArgs>();
  CLI::App* cmd = app.add_subcommand(
      "train-pose",
      "Train the pose-regression baseline (CNN -> tilt, pan) on the DCS face crops");
  cmd->add_option("--data", args->data, "HPID-layout data directory (`camrl dataset synth --out DIR` writes one)")
      ->required();
  cmd->add_option("--persons", args->persons, "persons to train on (e.g. 1-8)")
      ->capture_default_str();
  cmd->add_option("--out", args->out, "checkpoint file to write (atomically)")->required();
  cmd->add_option("--epochs", args->options.epochs, "passes over the data")->capture_default_str();
  cmd->add_option("--batch", args->options.batch, "mini-batch size")->capture_default_str();
  cmd->add_option("--seed", args->options.seed, "network init and shuffling seed")
      ->capture_default_str();
  cmd->add_option("--optimizer", args->optimizer, "adam | rmsprop (the paper's DQN optimiser; use --lr 1e-4)")->capture_default_str();
  cmd->add_option("--lr", args->lr, "learning rate")->capture_default_str();
  cmd->callback([args] { ExitOnError("train-pose", RunTrainPose(*args)); });
}

}  // namespace camrl::cli
