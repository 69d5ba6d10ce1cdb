// `camrl control` end to end: a generated video of a synthetic person drifting across the
// frame; the trained CCS agent's window must follow the face, and the Stay baseline, run
// on the same video, must fail the same check (so the check can fail).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "common/nn/checkpoint/checkpoint.h"
#include "common/nn/ddqn_learner.h"
#include "tools/render/image_files.h"
#include "tools/render/test_support.h"

namespace camrl::render {
namespace {

constexpr int kFrames = 200;
constexpr int kSide = 512;

struct DriftVideo {
  std::string path;
  std::vector<cv::Point2d> face;  // face centre per frame, frame pixels
};

// The person's frontal scene pasted on the CCS background at an offset moving smoothly
// (cosine ease) from `from` to `to` over kFrames frames, as the simulator pastes it.
DriftVideo WriteDriftVideo(const std::string& path, int person, cv::Point from, cv::Point to) {
  testing::Scene scene = testing::FrontalScene(person);
  const cv::Scalar bg = cv::mean(scene.image(cv::Rect(5, 5, 5, 5)));
  DriftVideo v;
  v.path = path;
  cv::VideoWriter writer(path, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 25, cv::Size(kSide, kSide));
  EXPECT_TRUE(writer.isOpened());
  for (int i = 0; i < kFrames; ++i) {
    const double s = 0.5 * (1 - std::cos(M_PI * i / (kFrames - 1)));
    const int ox = static_cast<int>(std::lround(from.x + s * (to.x - from.x)));
    const int oy = static_cast<int>(std::lround(from.y + s * (to.y - from.y)));
    cv::Mat frame(kSide, kSide, CV_8UC3, bg);
    scene.image.copyTo(frame(cv::Rect(ox, oy, 256, 256)));
    writer.write(frame);
    v.face.emplace_back(ox + scene.face_x, oy + scene.face_y);
  }
  writer.release();
  return v;
}

struct Followed {
  double final_error = 0;  // |cx - fx| + |cy - fy| after the last frame (CCS's metric)
  int final_z = 0;
  int frames = 0;
};

Followed RunControl(const DriftVideo& v, const std::string& agent_args, const std::string& dir,
                    const std::string& name) {
  const std::string track = dir + "/" + name + ".csv";
  auto r = testing::RunCamrl("control " + agent_args + " --video " + v.path + " --out " + dir + "/" + name +
                                 ".avi --track " + track,
                             dir + "/" + name + ".log");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  std::printf("%s", r.output.c_str());  // frames/s and agent steps/s for the test log
  auto rows = testing::ReadCsvRows(track);
  Followed f;
  f.frames = static_cast<int>(rows.size());
  if (rows.empty()) return f;
  const auto& last = rows.back();  // frame,cx,cy,z,...
  f.final_error = std::abs(last[1] - v.face.back().x) + std::abs(last[2] - v.face.back().y);
  f.final_z = static_cast<int>(last[3]);
  EXPECT_EQ(CountVideoFrames(dir + "/" + name + ".avi"), kFrames);
  return f;
}

// "Follows": after the last frame the face centre lies inside a target-size window (half-side
// z_f = 96, the paper's CCS target window) centred where the agent's window is, measured with the L1 distance CCS
// reports: |cx - fx| + |cy - fy| < 96 (which bounds each axis by 96).
constexpr double kFollowThresholdPx = 96;

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

// The held-out persons 11-15 (the agent never saw them), one drifting video each; every one
// must be followed. Measured with tests/data/ccs_cont_hint_g01_synth.ckpt: ddpg 32, 12, 24,
// 20, 14 px, Stay 181, 171, 212, 182, 193 px.
TEST(ControlCommand, TrainedCameraAgentFollowsADriftingPersonAndStayDoesNot) {
  const std::string dir = testing::MakeTempDir("control_follow");
  std::vector<double> trained_errors, stay_errors;
  for (int person = 11; person <= 15; ++person) {
    // The face drifts from near the frame centre (inside the default start window) to the
    // lower left, about 190 px (L1) away from the start window's centre.
    DriftVideo video = WriteDriftVideo(dir + "/drift.avi", person, {180, 110}, {40, 230});
    const double stay_distance = std::abs(256 - video.face.back().x) + std::abs(256 - video.face.back().y);
    ASSERT_GT(stay_distance, 1.5 * kFollowThresholdPx) << "the drift must end far from the start window";
    Followed trained = RunControl(
        video, "--checkpoint " + testing::SourcePath("tests/data/ccs_cont_hint_g01_synth.ckpt"), dir, "ddpg");
    Followed stay = RunControl(video, "--agent stay --env ccs-cont", dir, "stay");
    ASSERT_EQ(trained.frames, kFrames);
    ASSERT_EQ(stay.frames, kFrames);
    std::printf("person %d: final position error ddpg %.0f px (z %d), stay %.0f px\n", person,
                trained.final_error, trained.final_z, stay.final_error);
    EXPECT_LT(trained.final_error, kFollowThresholdPx) << "person " << person;
    EXPECT_GE(stay.final_error, kFollowThresholdPx) << "person " << person;
    trained_errors.push_back(trained.final_error);
    stay_errors.push_back(stay.final_error);
  }
  EXPECT_LT(Median(trained_errors), kFollowThresholdPx);
  EXPECT_GE(Median(stay_errors), kFollowThresholdPx);
  std::filesystem::remove_all(dir);
}

TEST(ControlCommandErrors, UnreadableVideoAndDroneCheckpointAreOneClearLine) {
  const std::string dir = testing::MakeTempDir("control_errors");
  const std::string ckpt = testing::SourcePath("tests/data/ccs_cont_hint_g01_synth.ckpt");
  {
    std::ofstream(dir + "/not_a_video.avi") << "plain text, not a video";
    auto r = testing::RunCamrl("control --checkpoint " + ckpt + " --video " + dir + "/not_a_video.avi --out " +
                                   dir + "/o.avi",
                               dir + "/log1.txt");
    EXPECT_EQ(r.exit_code, 1);
    EXPECT_NE(r.output.find("cannot read"), std::string::npos) << r.output;
    EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << r.output;
  }
  {
    auto r = testing::RunCamrl("control --checkpoint " + ckpt + " --video " + dir + "/absent.avi --out " + dir +
                                   "/o.avi",
                               dir + "/log2.txt");
    EXPECT_EQ(r.exit_code, 1);
    EXPECT_NE(r.output.find("no such video file"), std::string::npos) << r.output;
  }
  {
    // A DCS (drone, 5 actions) DDQN checkpoint.
    nn::DdqnOptions o;
    o.network.outputs = 5;
    nn::DdqnLearner learner(o);
    const std::string dcs = dir + "/dcs.ckpt";
    ASSERT_TRUE(checkpoint::SaveCheckpointFile(dcs, learner.Snapshot()).ok());
    DriftVideo video = WriteDriftVideo(dir + "/v.avi", 1, {100, 100}, {100, 100});
    auto r = testing::RunCamrl("control --checkpoint " + dcs + " --video " + video.path + " --out " + dir + "/o.avi",
                               dir + "/log3.txt");
    EXPECT_EQ(r.exit_code, 1);
    EXPECT_NE(r.output.find("needs a camera checkpoint"), std::string::npos) << r.output;
    EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << r.output;
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace camrl::render
