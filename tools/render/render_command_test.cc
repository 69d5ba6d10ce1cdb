// `camrl render` end to end (bin/camrl of this build): PNG strips of the right size, the CCS
// overview, readable videos with one frame per state, for the oracle and for the committed
// trained checkpoint; and its one-line errors.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "common/data/synth.h"
#include "common/env/env_data.h"
#include "common/env/evaluate.h"
#include "common/env/simulators.h"
#include "tools/render/episode_pictures.h"
#include "tools/render/image_files.h"
#include "tools/render/test_support.h"

namespace camrl::render {
namespace {

class RenderCommand : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    data_dir_ = new std::string(testing::MakeTempDir("render_data"));
    data::SynthOptions o;
    o.persons = 1;  // person 01 only: enough for a few episodes, quick to write
    ASSERT_TRUE(data::WriteSyntheticHpid(*data_dir_, o).ok());
  }
  static void TearDownTestSuite() {
    std::filesystem::remove_all(*data_dir_);
    delete data_dir_;
  }
  static std::string* data_dir_;
};
std::string* RenderCommand::data_dir_ = nullptr;

void ExpectEpisodeFiles(const std::string& out, int k, env::EnvKind kind, const PictureOptions& o) {
  char stem[64];
  std::snprintf(stem, sizeof stem, "%s/episode_%03d", out.c_str(), k);
  const int states = env::DefaultEpisodeLength(kind) + 1;
  cv::Mat strip = cv::imread(std::string(stem) + ".png");
  ASSERT_FALSE(strip.empty()) << stem;
  EXPECT_EQ(strip.size(), StripSize(states, o));
  const std::string frame_png = std::string(stem) + "_frame.png";
  if (kind == env::EnvKind::kDcs) {
    EXPECT_FALSE(std::filesystem::exists(frame_png));
  } else {
    EXPECT_EQ(cv::imread(frame_png).size(), cv::Size(512, 512));
  }
  EXPECT_EQ(CountVideoFrames(std::string(stem) + ".avi"), states);
}

TEST_F(RenderCommand, OracleEpisodesGiveStripsOverviewsAndVideos) {
  const std::string out = testing::MakeTempDir("render_oracle");
  for (const char* kind_name : {"dcs", "ccs"}) {
    const std::string dir = out + "/" + kind_name;
    auto r = testing::RunCamrl(std::string("render --env ") + kind_name + " --agent oracle --episodes 2 --data " +
                                   *data_dir_ + " --persons 1 --steps-per-strip 12 --out " + dir,
                               out + "/log.txt");
    ASSERT_EQ(r.exit_code, 0) << r.output;
    PictureOptions o;
    o.steps_per_strip = 12;
    const env::EnvKind kind = *env::ParseEnvKind(kind_name);
    for (int k = 0; k < 2; ++k) ExpectEpisodeFiles(dir, k, kind, o);
    EXPECT_FALSE(std::filesystem::exists(dir + "/episode_002.png"));
    EXPECT_NE(r.output.find("episode_001.avi"), std::string::npos) << r.output;
  }
  std::filesystem::remove_all(out);
}

TEST_F(RenderCommand, TrainedCheckpointEpisodesGiveStripsOverviewsAndVideos) {
  const std::string out = testing::MakeTempDir("render_ckpt");
  auto trained = testing::RunCamrl("render --env ccs-cont --checkpoint " +
                                       testing::SourcePath("tests/data/ccs_cont_hint_g01_synth.ckpt") +
                                       " --episodes 3 --data " + *data_dir_ + " --persons 1 --out " + out,
                                   out + "/log.txt");
  ASSERT_EQ(trained.exit_code, 0) << trained.output;
  for (int k = 0; k < 3; ++k) ExpectEpisodeFiles(out, k, env::EnvKind::kCcsCont, PictureOptions());
  EXPECT_NE(trained.output.find("episode 2  person 1"), std::string::npos) << trained.output;
  std::filesystem::remove_all(out);
}

// `camrl control` on a video that is one simulator frame, held still and stored losslessly,
// started from the episode's initial window, must take exactly the simulator's path: the
// same letterbox (identity at 512x512), the same crop kernel, the same window dynamics.
TEST_F(RenderCommand, ControlOnAStillSimulatorFrameRetracesTheRenderedEpisode) {
  const std::string out = testing::MakeTempDir("render_retrace");
  const std::string ckpt = testing::SourcePath("tests/data/ccs_cont_hint_g01_synth.ckpt");
  auto rendered = testing::RunCamrl("render --env ccs-cont --checkpoint " + ckpt + " --episodes 1 --data " +
                                        *data_dir_ + " --persons 1 --out " + out,
                                    out + "/log1.txt");
  ASSERT_EQ(rendered.exit_code, 0) << rendered.output;
  auto episode = testing::ReadCsvRows(out + "/episode_000.csv");  // t,action,a0,a1,a2,tilt,pan,cx,cy,z,...
  ASSERT_EQ(episode.size(), 101u);

  // The simulator's frame of episode 0 (what render drew), rebuilt from the same data.
  data::LoadOptions load;
  load.faces = false;
  load.scenes = data::ScenePoses::kCcs;
  auto dataset = data::LoadHpid(*data_dir_, {1}, load);
  ASSERT_TRUE(dataset.ok());
  env::EnvDataOptions prep;
  prep.dcs = false;
  auto env_data = env::PrepareEnvData(*dataset, prep);
  ASSERT_TRUE(env_data.ok());
  auto sim = env::MakeEnv(env::EnvKind::kCcsCont, *env_data);
  ASSERT_TRUE(sim.ok());
  (*sim)->Reset(env::EvalEpisodeSeed(env::kDefaultEvalSeed, 0));
  const env::EnvState start = (*sim)->state();
  ASSERT_EQ(start.cx, episode[0][7]);
  const auto* ccs = dynamic_cast<const env::CcsEnv*>(sim->get());
  ASSERT_NE(ccs, nullptr);
  cv::Mat frame(512, 512, CV_8UC3, const_cast<std::uint8_t*>(ccs->frame_pixels()));
  const std::string video = out + "/still.avi";
  {
    cv::VideoWriter writer(video, cv::CAP_FFMPEG, cv::VideoWriter::fourcc('M', 'P', 'N', 'G'), 10,
                           cv::Size(512, 512));  // PNG frames: lossless
    ASSERT_TRUE(writer.isOpened());
    for (int i = 0; i < 100; ++i) writer.write(frame);
  }
  auto controlled = testing::RunCamrl(
      "control --checkpoint " + ckpt + " --video " + video + " --out " + out + "/control.avi --track " + out +
          "/track.csv --start-window " + std::to_string(start.cx) + "," + std::to_string(start.cy) + "," +
          std::to_string(start.z),
      out + "/log2.txt");
  ASSERT_EQ(controlled.exit_code, 0) << controlled.output;
  auto track = testing::ReadCsvRows(out + "/track.csv");  // frame,cx,cy,z,...
  ASSERT_EQ(track.size(), 100u);
  for (int i = 0; i < 100; ++i) {
    ASSERT_EQ(track[i][1], episode[i + 1][7]) << "cx after action " << i;
    ASSERT_EQ(track[i][2], episode[i + 1][8]) << "cy after action " << i;
    ASSERT_EQ(track[i][3], episode[i + 1][9]) << "z after action " << i;
  }
  std::filesystem::remove_all(out);
}

TEST_F(RenderCommand, ErrorsAreOneLineNamingTheProblem) {
  const std::string out = testing::MakeTempDir("render_errors");
  auto no_agent = testing::RunCamrl("render --env dcs --data " + *data_dir_ + " --out " + out + "/a",
                                    out + "/log1.txt");
  EXPECT_EQ(no_agent.exit_code, 1);
  EXPECT_NE(no_agent.output.find("--checkpoint"), std::string::npos) << no_agent.output;
  EXPECT_EQ(std::count(no_agent.output.begin(), no_agent.output.end(), '\n'), 1) << no_agent.output;

  // A continuous (DDPG) checkpoint cannot drive the discrete drone.
  auto wrong = testing::RunCamrl("render --env dcs --agent ddpg --checkpoint " +
                                     testing::SourcePath("tests/data/ccs_cont_hint_g01_synth.ckpt") +
                                     " --data " + *data_dir_ + " --persons 1 --out " + out + "/b",
                                 out + "/log2.txt");
  EXPECT_EQ(wrong.exit_code, 1);
  EXPECT_NE(wrong.output.find("does not fit env dcs"), std::string::npos) << wrong.output;

  auto no_data = testing::RunCamrl("render --env dcs --agent stay --data " + out + "/nothing --out " + out + "/c",
                                   out + "/log3.txt");
  EXPECT_EQ(no_data.exit_code, 1);
  EXPECT_NE(no_data.output.find("split"), std::string::npos) << no_data.output;
  std::filesystem::remove_all(out);
}

}  // namespace
}  // namespace camrl::render
