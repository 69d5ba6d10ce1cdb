#include <gtest/gtest.h>

#include <algorithm>
#include <functional>
#include <random>
#include <opencv2/imgproc.hpp>

#include "common/env/env.h"
#include "common/env/simulators.h"
#include "common/env/test_env_data.h"

namespace camrl::env {
namespace {

EnvState CcsAt(int cx, int cy, int z, float fx = 256, float fy = 256) {
  EnvState s;
  s.cx = cx;
  s.cy = cy;
  s.z = z;
  s.fx = fx;
  s.fy = fy;
  return s;
}

EnvState Apply(const EnvState& s, int a) { return NextState(EnvKind::kCcs, s, Action::Discrete(a)); }
EnvState ApplyCont(const EnvState& s, float a0, float a1, float a2) {
  return NextState(EnvKind::kCcsCont, s, Action::Continuous(a0, a1, a2));
}

void ExpectWindow(const EnvState& s, int cx, int cy, int z) {
  EXPECT_EQ(s.cx, cx);
  EXPECT_EQ(s.cy, cy);
  EXPECT_EQ(s.z, z);
}

TEST(Ccs, EachDiscreteActionHasItsEffect) {
  EnvState s = CcsAt(256, 250, 100);
  ExpectWindow(Apply(s, kCcsStay), 256, 250, 100);
  ExpectWindow(Apply(s, kCcsDown), 256, 255, 100);
  ExpectWindow(Apply(s, kCcsUp), 256, 245, 100);
  ExpectWindow(Apply(s, kCcsRight), 261, 250, 100);
  ExpectWindow(Apply(s, kCcsLeft), 251, 250, 100);
  ExpectWindow(Apply(s, kCcsZoomIn), 256, 250, 90);
  ExpectWindow(Apply(s, kCcsZoomOut), 256, 250, 110);
}

TEST(Ccs, ZoomIsClampedTo64Through192) {
  ExpectWindow(Apply(CcsAt(256, 256, 64), kCcsZoomIn), 256, 256, 64);
  ExpectWindow(Apply(CcsAt(256, 256, 70), kCcsZoomIn), 256, 256, 64);
  ExpectWindow(Apply(CcsAt(256, 256, 192), kCcsZoomOut), 256, 256, 192);
  ExpectWindow(Apply(CcsAt(256, 256, 185), kCcsZoomOut), 256, 256, 192);
}

TEST(Ccs, CentreIsClampedToTheMarginOfTheNewZoom) {
  // At the low edge (z + 20) a zoom out pushes the centre inwards with the new z.
  ExpectWindow(Apply(CcsAt(120, 120, 100), kCcsZoomOut), 130, 130, 110);
  // At the high edge (512 - z - 20) likewise.
  ExpectWindow(Apply(CcsAt(392, 392, 100), kCcsZoomOut), 382, 382, 110);
  // Moves beyond an edge stop at it.
  ExpectWindow(Apply(CcsAt(120, 200, 100), kCcsLeft), 120, 200, 100);
  ExpectWindow(Apply(CcsAt(200, 122, 100), kCcsUp), 200, 120, 100);
  ExpectWindow(Apply(CcsAt(390, 200, 100), kCcsRight), 392, 200, 100);
  ExpectWindow(Apply(CcsAt(200, 390, 100), kCcsDown), 200, 392, 100);
  // Zoom clamp comes first: z 192 + 10 stays 192, so the margin is 212..300.
  ExpectWindow(Apply(CcsAt(212, 300, 192), kCcsZoomOut), 212, 300, 192);
}

TEST(Ccs, ContinuousActionScalesBy20ThenTruncates) {
  EnvState s = CcsAt(200, 200, 100);
  ExpectWindow(ApplyCont(s, 0.33f, -0.33f, 0.f), 206, 193, 100);
  ExpectWindow(ApplyCont(s, 1.f, -1.f, -1.f), 220, 180, 80);
  ExpectWindow(ApplyCont(s, 0.04f, -0.04f, 0.049f), 200, 199, 100);
}

// env.continuous_rounding "nearest" (a diagnostic): half up instead of the authors' int().
TEST(Ccs, ContinuousActionRoundsToNearestOnlyWhenAsked) {
  const EnvState s = CcsAt(200, 200, 100);
  auto nearest = [&](float a0, float a1, float a2) {
    return NextState(EnvKind::kCcsCont, s, Action::Continuous(a0, a1, a2), 1.f, true);
  };
  ExpectWindow(nearest(0.04f, -0.04f, 0.049f), 201, 199, 101);   // 200.8, 199.2, 100.98
  ExpectWindow(nearest(0.02f, -0.02f, -0.03f), 200, 200, 99);    // 200.4, 199.6, 99.4
  ExpectWindow(nearest(1.f, -1.f, -1.f), 220, 180, 80);
  ExpectWindow(ApplyCont(s, 0.02f, -0.02f, -0.03f), 200, 199, 99);  // the default truncates
}

// Why the option exists: under zero-mean action noise the authors' truncation moves a
// coordinate by about -0.5 px per step on average (int() of a positive value rounds down);
// rounding to the nearest pixel does not.
TEST(Ccs, TruncationDriftsTheZoomInUnderNoiseAndRoundingDoesNot) {
  std::mt19937 rng(5);
  std::normal_distribution<float> noise(0.f, 0.1f);
  for (bool round : {false, true}) {
    double moved = 0;
    const int n = 20000;
    for (int i = 0; i < n; ++i) {
      const EnvState next =
          NextState(EnvKind::kCcsCont, CcsAt(250, 250, 128), Action::Continuous(0.f, 0.f, noise(rng)), 1.f, round);
      moved += next.z - 128;
    }
    const double mean = moved / n;
    if (round) {
      EXPECT_NEAR(mean, 0.0, 0.06);
    } else {
      EXPECT_NEAR(mean, -0.5, 0.06);
    }
  }
}

TEST(Ccs, MakeEnvRoundsWhenItsOptionsSay) {
  EnvOptions o;
  o.round_to_nearest = true;
  auto made = MakeEnv(EnvKind::kCcsCont, testing::MakeTestEnvData(2), o);
  ASSERT_TRUE(made.ok()) << made.status().ToString();
  auto plain = MakeEnv(EnvKind::kCcsCont, testing::MakeTestEnvData(2), {});
  ASSERT_TRUE(plain.ok());
  (*made)->Reset(3);
  (*plain)->Reset(3);
  const EnvState before = (*made)->state();
  ASSERT_GT(before.z, kCcsMinZoom);  // a reset that can zoom in
  (*made)->Step(Action::Continuous(0.f, 0.f, -0.01f));   // z - 0.2
  (*plain)->Step(Action::Continuous(0.f, 0.f, -0.01f));
  EXPECT_EQ((*made)->state().z, before.z);
  EXPECT_EQ((*plain)->state().z, before.z - 1);
}

TEST(Ccs, ContinuousActionIsClippedToUnitBoxAndClampedLikeDiscrete) {
  ExpectWindow(ApplyCont(CcsAt(200, 200, 100), 7.f, -3.f, 0.f), 220, 180, 100);
  // z 180 + 20 -> 192 (clamped) -> centre margin 212..300.
  ExpectWindow(ApplyCont(CcsAt(200, 310, 180), 0.f, 0.f, 1.f), 212, 300, 192);
  ExpectWindow(ApplyCont(CcsAt(200, 200, 70), 0.f, 0.f, -1.f), 200, 200, 64);
}

// keras-rl's unclipped noisy action (actor.clip_noisy_action false): the env moves by 20 * a
// up to the wider bound, and clamps there.
TEST(Ccs, ContinuousActionBeyondTheUnitBoxMovesFurtherOnlyWithTheWiderBound) {
  const EnvState s = CcsAt(250, 250, 100);
  const Action a = Action::Continuous(1.5f, -1.25f, 0.f);
  ExpectWindow(NextState(EnvKind::kCcsCont, s, a), 270, 230, 100);
  ExpectWindow(NextState(EnvKind::kCcsCont, s, a, kMaxUnclippedAction), 280, 225, 100);
  ExpectWindow(NextState(EnvKind::kCcsCont, s, Action::Continuous(9.f, 0.f, 0.f), kMaxUnclippedAction),
               290, 250, 100);
}

TEST(Ccs, MakeEnvNamesABoundOtherThanTheTwoItKnows) {
  EnvOptions o;
  o.max_continuous_action = 1.5f;
  auto made = MakeEnv(EnvKind::kCcsCont, testing::MakeTestEnvData(1), o);
  ASSERT_FALSE(made.ok());
  EXPECT_NE(made.status().message().find("max_continuous_action is 1.5; it must be 1 or 2"),
            std::string::npos)
      << made.status().message();
  o.max_continuous_action = kMaxUnclippedAction;
  EXPECT_TRUE(MakeEnv(EnvKind::kCcsCont, testing::MakeTestEnvData(1), o).ok());
}

TEST(Ccs, ErrorMatchesHandComputedValues) {
  EXPECT_FLOAT_EQ(CcsError(100, 120, 96, 100.f, 120.f), 0.f);
  EXPECT_FLOAT_EQ(CcsError(196, 256, 160, 100.f, 256.f), (0.25f + 0.140625f) / 3);
  EXPECT_FLOAT_EQ(CcsError(0, 512, 224, 256.f, 256.f), (1.f + 1.f + 1.f) / 3);
  EXPECT_NEAR(CcsError(110, 100, 86, 100.5f, 105.f),
              ((10.0 / 128) * (10.0 / 128) + (9.5 / 256) * (9.5 / 256) + (5.0 / 256) * (5.0 / 256)) / 3,
              1e-7);
}

TEST(Ccs, ResetDrawsWithinTheSpecRanges) {
  auto env = MakeEnv(EnvKind::kCcs, testing::MakeTestEnvData(2)).value();
  int min_z = 1000, max_z = 0, min_off = 1000, max_off = -1;
  for (std::uint64_t seed = 0; seed < 5000; ++seed) {
    env->Reset(seed);
    const EnvState& s = env->state();
    ASSERT_GE(s.z, 64);
    ASSERT_LE(s.z, 192);
    ASSERT_GE(s.cx, s.z + 20);
    ASSERT_LT(s.cx, 512 - s.z - 20);
    ASSERT_GE(s.cy, s.z + 20);
    ASSERT_LT(s.cy, 512 - s.z - 20);
    ASSERT_GE(s.offset_x, 0);
    ASSERT_LE(s.offset_x, 256);
    ASSERT_LE(std::abs(s.tilt), 30);
    ASSERT_LE(std::abs(s.pan), 45);
    min_z = std::min(min_z, s.z);
    max_z = std::max(max_z, s.z);
    min_off = std::min(min_off, s.offset_y);
    max_off = std::max(max_off, s.offset_y);
    int pose = 0;
    while (kCcsTilts[pose / 7] != s.tilt || kCcsPans[pose % 7] != s.pan) ++pose;
    EXPECT_FLOAT_EQ(s.fx, s.offset_x + 100.f + pose);
    EXPECT_FLOAT_EQ(s.fy, s.offset_y + 120.f + s.subject);
    EXPECT_FLOAT_EQ(env->error(), CcsError(s.cx, s.cy, s.z, s.fx, s.fy));
  }
  EXPECT_EQ(min_z, 64);
  EXPECT_EQ(max_z, 192);
  EXPECT_EQ(min_off, 0);
  EXPECT_EQ(max_off, 256);
}

TEST(Ccs, FrameIsBackgroundWithTheScenePastedAtTheOffset) {
  auto made = MakeEnv(EnvKind::kCcs, testing::MakeTestEnvData(1)).value();
  auto* env = dynamic_cast<CcsEnv*>(made.get());
  ASSERT_NE(env, nullptr);
  env->Reset(11);
  const EnvState& s = env->state();
  const std::uint8_t* f = env->frame_pixels();
  auto px = [&](int x, int y) { return f + (y * 512 + x) * 3; };
  for (int y = 0; y < 512; y += 7) {
    for (int x = 0; x < 512; x += 5) {
      bool inside = x >= s.offset_x && x < s.offset_x + 256 && y >= s.offset_y && y < s.offset_y + 256;
      if (inside) {
        ASSERT_EQ(px(x, y)[0], x - s.offset_x);
        ASSERT_EQ(px(x, y)[1], y - s.offset_y);
      } else {
        ASSERT_EQ(px(x, y)[0], 7);
        ASSERT_EQ(px(x, y)[2], 7);
      }
    }
  }
}

TEST(Ccs, ObservationMatchesOpenCvResizeOfTheWindow) {
  auto made = MakeEnv(EnvKind::kCcs, testing::MakeTestEnvData(2)).value();
  auto* env = dynamic_cast<CcsEnv*>(made.get());
  std::vector<std::uint8_t> frame(kFrameBytes);
  std::vector<float> tensor(kFrameBytes);
  for (std::uint64_t seed = 0; seed < 20; ++seed) {
    env->Reset(seed);
    const EnvState& s = env->state();
    env->Observe(frame.data(), tensor.data());
    cv::Mat full(512, 512, CV_8UC3, const_cast<std::uint8_t*>(env->frame_pixels()));
    cv::Mat expected;
    cv::resize(full(cv::Rect(s.cx - s.z, s.cy - s.z, 2 * s.z, 2 * s.z)), expected, cv::Size(64, 64),
               0, 0, cv::INTER_LINEAR);
    int worst = 0;
    for (std::size_t i = 0; i < kFrameBytes; ++i) {
      worst = std::max(worst, std::abs(int(frame[i]) - int(expected.data[i])));
      ASSERT_FLOAT_EQ(tensor[i], frame[i] - kChannelMean[i % 3]);
    }
    EXPECT_LE(worst, 1) << "z=" << s.z;
  }
}

TEST(Ccs, EpisodeLastsOneHundredStepsAndIsDeterministic) {
  auto a = MakeEnv(EnvKind::kCcsCont, testing::MakeTestEnvData(2)).value();
  auto b = MakeEnv(EnvKind::kCcsCont, testing::MakeTestEnvData(2)).value();
  a->Reset(99);
  b->Reset(99);
  std::vector<std::uint8_t> fa(kFrameBytes), fb(kFrameBytes);
  for (int t = 1; t <= 100; ++t) {
    Action act = Action::Continuous(std::sin(t * 0.3f), std::cos(t * 0.7f), std::sin(t * 1.1f));
    StepResult ra = a->Step(act), rb = b->Step(act);
    EXPECT_EQ(ra.done, t == 100);
    ASSERT_EQ(ra.reward, rb.reward);
    a->Observe(fa.data(), nullptr);
    b->Observe(fb.data(), nullptr);
    ASSERT_EQ(fa, fb);
  }
}

// One subject (person 1, series 1) of all 93 poses, each filled in by `fill`.
data::Dataset OneSubject(const std::function<void(int index, data::PoseImage*)>& fill) {
  data::Dataset ds;
  ds.root = "memory";
  ds.persons = {1};
  data::Subject subject;
  subject.person = 1;
  subject.series = 1;
  subject.poses.resize(data::kPosesPerSeries);
  for (int i = 0; i < data::kPosesPerSeries; ++i) {
    data::PoseImage& p = subject.poses[i];
    p.index = i;
    data::HpidPoseOfIndex(i, &p.tilt, &p.pan);
    fill(i, &p);
  }
  ds.subjects.push_back(subject);
  return ds;
}

TEST(EnvData, BackgroundIsThePatchMeanAndPaintsLeftColumnsAndBottomRows) {
  data::Dataset ds = OneSubject([](int, data::PoseImage* pose) {
    data::PoseImage& p = *pose;
    p.face.assign(kFrameBytes, 1);
    p.scene.assign(data::kSceneBytes, 200);
    // The patch rows/cols 5..9: B = x, G = y, R = 10.
    for (int y = 5; y < 10; ++y)
      for (int x = 5; x < 10; ++x) {
        std::uint8_t* px = &p.scene[(y * 256 + x) * 3];
        px[0] = static_cast<std::uint8_t>(x);
        px[1] = static_cast<std::uint8_t>(2 * y);
        px[2] = 10;
      }
    p.scene_box = {128.f, 100.f, 80.f, 90.f};
  });
  auto d = PrepareEnvData(ds);
  ASSERT_TRUE(d.ok()) << d.status().ToString();
  const CcsImage& img = (*d)->subjects[0].ccs[0];
  EXPECT_EQ(img.background[0], 7);
  EXPECT_EQ(img.background[1], 14);
  EXPECT_EQ(img.background[2], 10);
  auto at = [&](int x, int y, int c) { return img.scene[(y * 256 + x) * 3 + c]; };
  EXPECT_EQ(at(4, 100, 0), 7);    // left 5 columns painted
  EXPECT_EQ(at(5, 100, 0), 200);  // column 5 kept
  EXPECT_EQ(at(100, 255, 1), 14); // bottom 2 rows painted
  EXPECT_EQ(at(100, 254, 1), 14);
  EXPECT_EQ(at(100, 253, 1), 200);
  EXPECT_FLOAT_EQ(img.face_cx, 128.f);
  EXPECT_EQ((*d)->subjects[0].faces.size(), 91u);

  ds.subjects[0].poses[data::HpidPoseIndex(30, 45)].scene.clear();
  auto missing = PrepareEnvData(ds);
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.status().message().find("tilt 30 pan 45"), std::string::npos);
}

// env.face_centre "code": the authors' preprocessing truncates the scaled box corners, after
// clipping the box to the image, and floors their mean. Expected values from their formula
// evaluated in Python: box (190, 100, 81, 120) -> corners (100, 35, 153, 142) -> (126, 88);
// box (20, 280, 60, 40), clipped at the left and bottom -> (0, 231, 33, 256) -> (16, 243).
TEST(EnvData, CodeFaceCentreIsTheAuthorsWholePixelCentreOfTheClippedBox) {
  data::Dataset ds = OneSubject([](int i, data::PoseImage* pose) {
    data::PoseImage& p = *pose;
    p.scene.assign(data::kSceneBytes, 100);
    p.box = i % 2 == 0 ? data::FaceBox{190, 100, 81, 120} : data::FaceBox{20, 280, 60, 40};
    const float sx = 256.f / 384, sy = 256.f / 288;
    p.scene_box = {p.box.cx * sx, p.box.cy * sy, p.box.w * sx, p.box.h * sy};
  });
  EnvDataOptions options;
  options.dcs = false;
  auto box = PrepareEnvData(ds, options);
  options.face_centre = FaceCentre::kCode;
  auto code = PrepareEnvData(ds, options);
  ASSERT_TRUE(box.ok() && code.ok());
  for (int k = 0; k < kCcsNumPoses; ++k) {
    const CcsImage& b = (*box)->subjects[0].ccs[k];
    const CcsImage& c = (*code)->subjects[0].ccs[k];
    const bool even = data::HpidPoseIndex(c.tilt, c.pan) % 2 == 0;
    EXPECT_FLOAT_EQ(c.face_cx, even ? 126.f : 16.f) << k;
    EXPECT_FLOAT_EQ(c.face_cy, even ? 88.f : 243.f) << k;
    EXPECT_FLOAT_EQ(b.face_cx, even ? 190.f * 256 / 384 : 20.f * 256 / 384) << k;
    EXPECT_FLOAT_EQ(b.face_cy, even ? 100.f * 256 / 288 : 280.f * 256 / 288) << k;
  }
  EXPECT_EQ(ParseFaceCentre("code").value(), FaceCentre::kCode);
  EXPECT_EQ(ParseFaceCentre("box").value(), FaceCentre::kBox);
  auto bad = ParseFaceCentre("centre");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find("'centre'"), std::string::npos);
}

}  // namespace
}  // namespace camrl::env
