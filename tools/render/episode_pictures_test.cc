// Episode recording and the pictures drawn from it (test data from common/env, no files).
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "common/env/evaluate.h"
#include "common/env/test_env_data.h"
#include "tools/render/episode_pictures.h"
#include "tools/render/episode_record.h"
#include "tools/render/image_files.h"
#include "tools/render/test_support.h"

namespace camrl::render {
namespace {

EpisodeRecord Record(env::EnvKind kind, env::Agent& agent, int episode, std::uint64_t seed = 7) {
  auto data = env::testing::MakeTestEnvData(3);
  auto environment = env::MakeEnv(kind, data);
  EXPECT_TRUE(environment.ok());
  auto record = RecordEpisode(**environment, *data, agent, seed, episode);
  EXPECT_TRUE(record.ok()) << record.status().ToString();
  return std::move(record).value();
}

TEST(RecordEpisode, StartsAndEndsWhereTheEvaluationProtocolDoes) {
  auto data = env::testing::MakeTestEnvData(3);
  auto oracle = env::MakeOracleAgent();
  for (env::EnvKind kind : {env::EnvKind::kDcs, env::EnvKind::kCcs, env::EnvKind::kCcsCont}) {
    env::EvalOptions o;
    o.episodes = 4;
    o.seed = 7;
    auto eval = env::Evaluate(kind, data, *oracle, o);
    ASSERT_TRUE(eval.ok());
    for (int k = 0; k < 4; ++k) {
      EpisodeRecord r = Record(kind, *oracle, k);
      ASSERT_EQ(r.steps.size(), static_cast<std::size_t>(env::DefaultEpisodeLength(kind) + 1));
      const env::EnvState& first = r.steps.front().state;
      const env::EnvState& last = r.steps.back().state;
      EXPECT_EQ(first.subject, eval->initial_states[k].subject);
      EXPECT_EQ(first.tilt, eval->initial_states[k].tilt);
      EXPECT_EQ(first.pan, eval->initial_states[k].pan);
      EXPECT_EQ(first.cx, eval->initial_states[k].cx);
      EXPECT_EQ(first.z, eval->initial_states[k].z);
      EXPECT_EQ(last.tilt, eval->final_states[k].tilt);
      EXPECT_EQ(last.pan, eval->final_states[k].pan);
      EXPECT_EQ(last.cx, eval->final_states[k].cx);
      EXPECT_EQ(last.cy, eval->final_states[k].cy);
      EXPECT_EQ(last.z, eval->final_states[k].z);
      EXPECT_TRUE(r.steps[0].has_action);
      EXPECT_FALSE(r.steps.back().has_action);
      EXPECT_EQ(r.ccs_frame.empty(), kind == env::EnvKind::kDcs);
    }
  }
}

TEST(RecordEpisode, KeepsTheObservationTheAgentSaw) {
  // Test faces encode (subject, tilt index, pan index) in their pixels.
  auto stay = env::MakeStayAgent();
  EpisodeRecord r = Record(env::EnvKind::kDcs, *stay, 2);
  const env::EnvState& s = r.steps[10].state;
  int t = 0, p = 0;
  while (env::kDcsTilts[t] != s.tilt) ++t;
  while (env::kDcsPans[p] != s.pan) ++p;
  EXPECT_EQ(r.steps[10].observation[0], s.subject);
  EXPECT_EQ(r.steps[10].observation[1], t * 16);
  EXPECT_EQ(r.steps[10].observation[2], p * 16);
}

TEST(ActionLabel, NamesDiscreteActionsAndGivesContinuousOnesInPixels) {
  EXPECT_EQ(ActionLabel(env::EnvKind::kDcs, env::Action::Discrete(env::kDcsPanUp)), "pan+");
  EXPECT_EQ(ActionLabel(env::EnvKind::kCcs, env::Action::Discrete(env::kCcsZoomIn)), "zoom in");
  EXPECT_EQ(ActionLabel(env::EnvKind::kCcsCont, env::Action::Continuous(0.5f, -2.f, 0.f)),
            "(+10,-20,+0)px");
}

TEST(EpisodeStrip, HasOneTilePerStateInRowsOfStepsPerStrip) {
  auto oracle = env::MakeOracleAgent();
  PictureOptions o;
  o.tile_side = 96;
  o.steps_per_strip = 7;
  EpisodeRecord r = Record(env::EnvKind::kDcs, *oracle, 1);
  cv::Mat strip = DrawEpisodeStrip(r, o);
  EXPECT_EQ(strip.size(), StripSize(51, o));
  const cv::Size one_row = StripSize(7, o), two_rows = StripSize(14, o);
  EXPECT_EQ(StripSize(51, o).width, one_row.width);
  EXPECT_EQ(StripSize(51, o).height - one_row.height, 7 * (two_rows.height - one_row.height));
  // The first tile is the initial observation, upscaled by nearest neighbour.
  const int x0 = 4, y0 = 22 + 4;
  const cv::Vec3b px = strip.at<cv::Vec3b>(y0 + 10, x0 + 10);
  EXPECT_EQ(px[0], r.steps[0].observation[0]);
  EXPECT_EQ(px[1], r.steps[0].observation[1]);
  EXPECT_EQ(px[2], r.steps[0].observation[2]);
  EXPECT_FALSE(ValidatePictureOptions(PictureOptions{32, 10, 10, ""}).ok());
  EXPECT_FALSE(ValidatePictureOptions(PictureOptions{128, 0, 10, ""}).ok());
}

TEST(CcsOverview, DrawsTheFinalWindowOnTheSimulatorFrame) {
  auto oracle = env::MakeOracleAgent();
  EpisodeRecord r = Record(env::EnvKind::kCcs, *oracle, 0);
  cv::Mat overview = DrawCcsOverview(r);
  ASSERT_EQ(overview.size(), cv::Size(512, 512));
  const env::EnvState& last = r.steps.back().state;
  // Green (60, 200, 60) on the final window's left edge, below the legend.
  const cv::Vec3b edge = overview.at<cv::Vec3b>(last.cy + last.z / 2, last.cx - last.z);
  EXPECT_EQ(edge, cv::Vec3b(60, 200, 60));
  // Far from every drawing (bottom-right corner region, outside the scene) it is the frame.
  const std::uint8_t* f = &r.ccs_frame[(511 * 512 + 511) * 3];
  const cv::Vec3b corner = overview.at<cv::Vec3b>(511, 511);
  if (last.cx + last.z < 500 && last.cy + last.z < 500) {
    EXPECT_EQ(corner, cv::Vec3b(f[0], f[1], f[2]));
  }
}

TEST(EpisodeVideo, HasOneFramePerStateAndOpensWithVideoCapture) {
  const std::string dir = testing::MakeTempDir("video");
  auto oracle = env::MakeOracleAgent();
  for (env::EnvKind kind : {env::EnvKind::kDcs, env::EnvKind::kCcsCont}) {
    EpisodeRecord r = Record(kind, *oracle, 3);
    const std::string path = dir + "/" + env::EnvKindName(kind) + ".avi";
    ASSERT_TRUE(WriteEpisodeVideo(r, path, PictureOptions()).ok());
    EXPECT_EQ(CountVideoFrames(path), static_cast<int>(r.steps.size()));
    cv::VideoCapture capture(path);
    cv::Mat frame;
    ASSERT_TRUE(capture.read(frame));
    EXPECT_EQ(frame.size(), VideoFrameSize(kind));
  }
}

TEST(ImageFiles, RefuseUnknownExtensionsAndUnwritablePlaces) {
  auto gif = VideoFile::Create("/tmp/x.gif", 10, cv::Size(64, 64));
  ASSERT_FALSE(gif.ok());
  EXPECT_NE(gif.status().message().find(".avi"), std::string::npos);
  EXPECT_FALSE(VideoFile::Create("/nonexistent-dir/x.avi", 10, cv::Size(64, 64)).ok());
  EXPECT_FALSE(WritePng("/nonexistent-dir/x.png", cv::Mat(8, 8, CV_8UC3)).ok());
  EXPECT_FALSE(WritePng("/tmp/x.jpg", cv::Mat(8, 8, CV_8UC3)).ok());
  EXPECT_EQ(CountVideoFrames("/nonexistent-dir/x.avi"), -1);
}

}  // namespace
}  // namespace camrl::render
