// The pose-regression baseline: training on a synthetic 2-person HPID reduces the loss, a
// checkpoint round trip predicts identically through the eval agent, and the control rule.
#include "learner/pose_training.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "common/data/dataset.h"
#include "common/data/synth.h"
#include "common/env/env_data.h"
#include "common/nn/checkpoint/checkpoint.h"

namespace camrl::learner {
namespace {

namespace fs = std::filesystem;

class PoseTrainingTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new fs::path(fs::temp_directory_path() /
                        ("camrl_pose_test_" + std::to_string(::getpid())));
    data::SynthOptions synth;
    synth.persons = 2;
    synth.seed = 3;
    ASSERT_TRUE(data::WriteSyntheticHpid(dir_->string(), synth).ok());
    data::LoadOptions load;
    load.scenes = data::ScenePoses::kNone;
    auto dataset = data::LoadHpid(dir_->string(), {1, 2}, load);
    ASSERT_TRUE(dataset.ok()) << dataset.status().ToString();
    env::EnvDataOptions prep;
    prep.ccs = false;
    auto env_data = env::PrepareEnvData(*dataset, prep);
    ASSERT_TRUE(env_data.ok()) << env_data.status().ToString();
    auto samples = DcsPoseSamples(**env_data);
    ASSERT_TRUE(samples.ok());
    samples_ = new PoseSamples(std::move(samples).value());
  }
  static void TearDownTestSuite() {
    std::error_code ec;
    fs::remove_all(*dir_, ec);
    delete dir_;
    delete samples_;
  }
  static fs::path* dir_;
  static PoseSamples* samples_;
};
fs::path* PoseTrainingTest::dir_ = nullptr;
PoseSamples* PoseTrainingTest::samples_ = nullptr;

TEST_F(PoseTrainingTest, SamplesAreTheWholeDcsGridOfEverySubject) {
  EXPECT_EQ(samples_->n, 2 * 2 * env::kDcsNumTilts * env::kDcsNumPans);
  EXPECT_EQ(samples_->frames.size(), std::size_t(samples_->n) * kFrameBytes);
  EXPECT_EQ(samples_->tilt_pan[0], -60.f);
  EXPECT_EQ(samples_->tilt_pan[1], -90.f);
}

TEST_F(PoseTrainingTest, AFewEpochsReduceTheLossAndTheError) {
  PoseTrainOptions options;
  options.epochs = 4;
  nn::PoseRegressor regressor(DefaultPoseRegressorOptions(1));
  float mae_t0 = 0, mae_p0 = 0;
  PoseMae(*samples_, &regressor, &mae_t0, &mae_p0);
  int calls = 0;
  auto history = TrainPoseRegressor(*samples_, options, &regressor,
                                    [&](const PoseEpochStats&) { ++calls; });
  ASSERT_TRUE(history.ok()) << history.status().ToString();
  ASSERT_EQ(history->size(), 4u);
  EXPECT_EQ(calls, 4);
  EXPECT_LT(history->back().loss, 0.7f * history->front().loss);
  EXPECT_LT(history->back().mae_pan, mae_p0);
}

TEST_F(PoseTrainingTest, RejectsBadOptions) {
  nn::PoseRegressor regressor(nn::PoseRegressorOptions{});
  PoseTrainOptions options;
  options.epochs = 0;
  EXPECT_FALSE(TrainPoseRegressor(*samples_, options, &regressor).ok());
  EXPECT_FALSE(TrainPoseRegressor(PoseSamples{}, PoseTrainOptions{}, &regressor).ok());
}

TEST_F(PoseTrainingTest, CheckpointRoundTripPredictsIdenticallyThroughTheAgent) {
  nn::PoseRegressor regressor(nn::PoseRegressorOptions{});
  PoseTrainOptions options;
  options.epochs = 1;
  ASSERT_TRUE(TrainPoseRegressor(*samples_, options, &regressor).ok());
  const std::string path = (*dir_ / "pose.ckpt").string();
  ASSERT_TRUE(checkpoint::SaveCheckpointFile(path, regressor.Snapshot()).ok());

  const int n = 40;
  std::vector<float> pred(2 * n);
  regressor.Predict(nn::Observations::Frames(samples_->frames.data(), n), pred.data());

  nn::PoseRegressor restored(nn::PoseRegressorOptions{});
  ASSERT_TRUE(checkpoint::RestoreLearnerFromFile(path, &restored).ok());
  std::vector<float> pred2(2 * n);
  restored.Predict(nn::Observations::Frames(samples_->frames.data(), n), pred2.data());
  EXPECT_EQ(pred, pred2);

  auto agent = LoadPoseRegressionAgent(path, env::EnvKind::kDcs);
  ASSERT_TRUE(agent.ok()) << agent.status().ToString();
  env::AgentInput input;
  input.kind = env::EnvKind::kDcs;
  input.n = n;
  input.frames = samples_->frames.data();
  std::vector<env::Action> actions(n);
  ASSERT_TRUE((*agent)->Act(input, actions.data()).ok());
  for (int i = 0; i < n; ++i) {
    EXPECT_EQ(actions[i].discrete, PoseControlAction(pred[2 * i], pred[2 * i + 1])) << i;
  }
  EXPECT_FALSE(LoadPoseRegressionAgent(path, env::EnvKind::kCcs).ok());
  EXPECT_FALSE(LoadPoseRegressionAgent((*dir_ / "missing.ckpt").string(), env::EnvKind::kDcs).ok());
}

TEST(PoseControlActionTest, CorrectsTiltFirstThenPanThenStays) {
  EXPECT_EQ(PoseControlAction(40.f, 60.f), env::kDcsTiltDown);
  EXPECT_EQ(PoseControlAction(-20.f, 60.f), env::kDcsTiltUp);
  EXPECT_EQ(PoseControlAction(3.f, 60.f), env::kDcsPanDown);
  EXPECT_EQ(PoseControlAction(-3.f, -20.f), env::kDcsPanUp);
  EXPECT_EQ(PoseControlAction(5.f, -7.f), env::kDcsStay);
}

TEST(PoseControlActionTest, HalfAGridStepAroundZeroIsTheThreshold) {
  EXPECT_EQ(PoseControlAction(7.4f, 0.f), env::kDcsStay);
  EXPECT_EQ(PoseControlAction(7.5f, 0.f), env::kDcsStay);   // tie: toward 0
  EXPECT_EQ(PoseControlAction(-7.5f, 0.f), env::kDcsStay);  // symmetric
  EXPECT_EQ(PoseControlAction(7.6f, 0.f), env::kDcsTiltDown);
  EXPECT_EQ(PoseControlAction(-7.6f, 0.f), env::kDcsTiltUp);
  EXPECT_EQ(PoseControlAction(0.f, 7.6f), env::kDcsPanDown);
  EXPECT_EQ(PoseControlAction(0.f, -7.6f), env::kDcsPanUp);
  // Far outside the grid still means one step toward 0.
  EXPECT_EQ(PoseControlAction(500.f, 0.f), env::kDcsTiltDown);
  EXPECT_EQ(PoseControlAction(0.f, -500.f), env::kDcsPanUp);
}

}  // namespace
}  // namespace camrl::learner
