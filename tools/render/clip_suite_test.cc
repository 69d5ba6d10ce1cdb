// The clip suite's ground truth is where the face was drawn, its files round-trip, and the
// track score is the medians it documents.
#include "tools/render/clip_suite.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include <opencv2/imgproc.hpp>

#include "tools/render/image_files.h"
#include "tools/render/test_support.h"

namespace camrl::render {
namespace {

// A black picture with a white face box (40 x 50 centred at (121, 100), pixel edges as the
// coordinates: columns 101..140 cover [101, 141)); without the box when
// `box` is false.
env::CcsImage BoxPicture(bool box) {
  env::CcsImage img;
  img.face_cx = 121;
  img.face_cy = 100;
  img.face_w = 40;
  img.face_h = 50;
  cv::Mat scene(data::kSceneSide, data::kSceneSide, CV_8UC3, cv::Scalar(0, 0, 0));
  if (box) scene(cv::Rect(101, 75, 40, 50)).setTo(cv::Scalar(255, 255, 255));
  img.scene.assign(scene.data, scene.data + data::kSceneBytes);
  return img;
}

// The columns or rows where the box covers at least half a pixel: the frame with the box
// against the same frame without it.
cv::Rect DrawnBox(const cv::Mat& with, const cv::Mat& without) {
  cv::Mat diff, grey, mask;
  cv::absdiff(with, without, diff);
  cv::cvtColor(diff, grey, cv::COLOR_BGR2GRAY);
  cv::threshold(grey, mask, 127, 255, cv::THRESH_BINARY);
  return cv::boundingRect(mask);
}

TEST(ClipSuite, TruthIsWhereTheFaceWasDrawn) {
  const env::CcsImage box = BoxPicture(true), plain = BoxPicture(false);
  int checked = 0;
  for (ClipBackdrop backdrop : {ClipBackdrop::kGrey, ClipBackdrop::kChecker, ClipBackdrop::kStripes}) {
    for (double width : {40.0, 57.0, 100.0, 230.0}) {
      for (ClipPath path : {ClipPath::kLine, ClipPath::kCircle}) {
        ClipSpec spec;
        spec.backdrop = backdrop;
        spec.face_width = width;
        spec.path = path;
        spec.x0 = 300, spec.y0 = 200, spec.x1 = path == ClipPath::kLine ? 650 : 120, spec.y1 = 380;
        spec.frames = 20;
        spec.seed = 5;
        const cv::Mat backdrop_image = PaintClipBackdrop(spec);
        for (int f : {0, 7, 19}) {
          FaceTruth t, t_plain;
          const cv::Mat with = RenderClipFrame(spec, box, backdrop_image, f, &t);
          const cv::Mat without = RenderClipFrame(spec, plain, backdrop_image, f, &t_plain);
          const cv::Rect drawn = DrawnBox(with, without);
          ASSERT_FALSE(drawn.empty());
          // A box cut by the frame's edge has its drawn part's centre, not the face's.
          if (drawn.x == 0 || drawn.y == 0 || drawn.br().x == kClipWidth || drawn.br().y == kClipHeight) continue;
          EXPECT_NEAR(drawn.x + drawn.width / 2.0, t.x, 1.0) << width << " frame " << f;
          EXPECT_NEAR(drawn.y + drawn.height / 2.0, t.y, 1.0) << width << " frame " << f;
          EXPECT_NEAR(drawn.width, t.width, 1.5) << width << " frame " << f;
          EXPECT_NEAR(t.width, width, 0.02 * width);
          // The truth is the path's point up to the whole-pixel placement.
          const cv::Point2d p = ClipPathAt(spec, f);
          EXPECT_NEAR(t.x, p.x, 0.5 + width / 256.0);
          EXPECT_NEAR(t.y, p.y, 0.5 + width / 256.0);
          EXPECT_EQ(t.frame, f);
          ++checked;
        }
      }
    }
  }
  EXPECT_GE(checked, 3 * 4 * 2 * 3 - 6);
}

TEST(ClipSuite, BackdropsAreNotTheUniformCcsBackground) {
  ClipSpec spec;
  for (ClipBackdrop b : {ClipBackdrop::kChecker, ClipBackdrop::kStripes}) {
    spec.backdrop = b;
    cv::Scalar mean, stddev;
    cv::meanStdDev(PaintClipBackdrop(spec), mean, stddev);
    EXPECT_GT(stddev[0] + stddev[1] + stddev[2], 20) << ClipBackdropName(b);
  }
}

TEST(ClipSuite, WrittenClipAndTruthRoundTrip) {
  const std::string dir = testing::MakeTempDir("clip_round_trip");
  env::EnvData data;
  env::EnvSubject subject;
  subject.person = 11;
  subject.ccs.push_back(BoxPicture(true));
  data.subjects.push_back(subject);
  std::vector<ClipSpec> suite = StandardClipSuite(data, 6, 3);
  ASSERT_EQ(suite.size(), 6u);
  ASSERT_TRUE(WriteClip(suite[1], data, dir + "/c").ok());
  EXPECT_EQ(CountVideoFrames(dir + "/c/clip.avi"), 6);
  auto truth = ReadTruthCsv(dir + "/c/truth.csv");
  ASSERT_TRUE(truth.ok()) << truth.status().message();
  ASSERT_EQ(truth->size(), 6u);
  const cv::Mat backdrop = PaintClipBackdrop(suite[1]);
  for (int f = 0; f < 6; ++f) {
    FaceTruth t;
    RenderClipFrame(suite[1], data.subjects[0].ccs[0], backdrop, f, &t);
    EXPECT_NEAR((*truth)[f].x, t.x, 1e-3);
    EXPECT_NEAR((*truth)[f].y, t.y, 1e-3);
    EXPECT_NEAR((*truth)[f].width, t.width, 1e-3);
  }
  std::ofstream(dir + "/bad.csv") << "frame,face_x,face_y,face_width\n0,1,2,3\n2,1,2,3\n";
  auto bad = ReadTruthCsv(dir + "/bad.csv");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find("line 3"), std::string::npos) << bad.status().message();
  std::filesystem::remove_all(dir);
}

TEST(ClipSuite, ScoreIsTheMedianOfThePerFrameErrors) {
  std::vector<WindowAtFrame> track(3);
  std::vector<FaceTruth> truth(3);
  for (int i = 0; i < 3; ++i) {
    track[i].frame = truth[i].frame = i;
    truth[i].x = 100;
    truth[i].y = 50;
    truth[i].width = 20;
    track[i].video_cx = 100 + 10 * i;  // position errors 0, 13, 26
    track[i].video_cy = 50 - 3 * i;
    track[i].z = 96 + 4 * i * i;       // zoom errors 0, 4, 16
  }
  auto s = ScoreTrack(track, truth);
  ASSERT_TRUE(s.ok());
  EXPECT_EQ(s->frames, 3);
  EXPECT_DOUBLE_EQ(s->position_px, 13);
  EXPECT_DOUBLE_EQ(s->position_widths, 0.65);
  EXPECT_DOUBLE_EQ(s->zoom_px, 4);
  truth.pop_back();
  EXPECT_FALSE(ScoreTrack(track, truth).ok());
}

}  // namespace
}  // namespace camrl::render
