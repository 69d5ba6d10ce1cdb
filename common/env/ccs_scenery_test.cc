// CCS domain randomisation (EnvOptions::scenery): each option changes the frames as its
// contract says, the draws are a function of the episode seed, and with every option off the
// simulator paints exactly the frames it painted before the options existed.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <set>
#include <vector>

#include "common/env/env.h"
#include "common/env/simulators.h"
#include "common/env/test_env_data.h"

namespace camrl::env {
namespace {

std::uint64_t Fnv(const std::uint8_t* p, std::size_t n, std::uint64_t h = 1469598103934665603ull) {
  for (std::size_t i = 0; i < n; ++i) h = (h ^ p[i]) * 1099511628211ull;
  return h;
}

// The frames and window states of 20 episodes of `kind` under a fixed action sequence (the
// observation is the window of the frame; it is not hashed itself because the crop kernel's
// vector and scalar paths may differ by a level).
std::uint64_t EpisodesChecksum(EnvKind kind, const EnvOptions& options) {
  auto env = MakeEnv(kind, testing::MakeTestEnvData(3), options);
  EXPECT_TRUE(env.ok());
  auto* ccs = static_cast<CcsEnv*>(env->get());
  std::uint64_t h = 1469598103934665603ull;
  for (std::uint64_t seed = 0; seed < 20; ++seed) {
    ccs->Reset(seed * 7919);
    h = Fnv(ccs->frame_pixels(), std::size_t{kCcsFrameSide} * kCcsFrameSide * 3, h);
    for (int t = 0; t < 12; ++t) {
      const int window[3] = {ccs->state().cx, ccs->state().cy, ccs->state().z};
      h = Fnv(reinterpret_cast<const std::uint8_t*>(window), sizeof window, h);
      ccs->Step(kind == EnvKind::kCcs ? Action::Discrete(t % 7)
                                      : Action::Continuous(0.3f * (t % 3) - 0.3f, 0.5f, -0.4f));
    }
  }
  return h;
}

// Measured on the simulator before the randomisation options were added.
TEST(CcsScenery, DefaultOptionsPaintTheFramesTheyAlwaysDid) {
  EXPECT_EQ(EpisodesChecksum(EnvKind::kCcs, EnvOptions()), 14605404224545978303ull);
  EXPECT_EQ(EpisodesChecksum(EnvKind::kCcsCont, EnvOptions()), 12012775783150639089ull);
}

// The test data with face boxes (40 x 50 scene px), which the face-width option scales by.
std::shared_ptr<const EnvData> DataWithFaceBoxes() {
  static const std::shared_ptr<const EnvData> data = [] {
    auto d = std::make_shared<EnvData>(*testing::MakeTestEnvData(3));
    for (EnvSubject& s : d->subjects)
      for (CcsImage& img : s.ccs) {
        img.face_w = 40;
        img.face_h = 50;
      }
    return d;
  }();
  return data;
}

std::unique_ptr<CcsEnv> MakeCcs(const SceneryOptions& scenery, EnvKind kind = EnvKind::kCcs) {
  EnvOptions o;
  o.scenery = scenery;
  auto env = MakeEnv(kind, DataWithFaceBoxes(), o);
  EXPECT_TRUE(env.ok()) << env.status().message();
  return std::unique_ptr<CcsEnv>(static_cast<CcsEnv*>(env->release()));
}

const std::uint8_t* Pixel(const CcsEnv& env, int x, int y) {
  return env.frame_pixels() + (static_cast<std::size_t>(y) * kCcsFrameSide + x) * 3;
}

std::uint64_t FrameHash(const CcsEnv& env) {
  return Fnv(env.frame_pixels(), std::size_t{kCcsFrameSide} * kCcsFrameSide * 3);
}

SceneryOptions Everything() {
  SceneryOptions o;
  o.background_prob = 0.5f;
  o.face_width_min = 30;
  o.face_width_max = 120;
  o.brightness = 30;
  o.contrast = 0.3f;
  o.colour = 0.2f;
  o.shake_px = 6;
  return o;
}

TEST(CcsScenery, DrawsAreAFunctionOfTheEpisodeSeed) {
  auto a = MakeCcs(Everything()), b = MakeCcs(Everything());
  std::set<std::uint64_t> distinct;
  std::vector<std::uint8_t> obs_a(kFrameBytes), obs_b(kFrameBytes);
  for (std::uint64_t seed : {3ull, 11ull, 12ull, 999ull}) {
    a->Reset(seed);
    b->Reset(seed);
    EXPECT_EQ(FrameHash(*a), FrameHash(*b)) << seed;
    distinct.insert(FrameHash(*a));
    for (int t = 0; t < 5; ++t) {
      a->Observe(obs_a.data(), nullptr);
      b->Observe(obs_b.data(), nullptr);
      EXPECT_EQ(obs_a, obs_b) << "seed " << seed << " step " << t;
      a->Step(Action::Discrete(t % 7));
      b->Step(Action::Discrete(t % 7));
    }
  }
  EXPECT_EQ(distinct.size(), 4u);
}

TEST(CcsScenery, TheInitialStateOfASeedIsThePapersWhateverIsRandomised) {
  auto plain = MakeEnv(EnvKind::kCcs, DataWithFaceBoxes());
  ASSERT_TRUE(plain.ok());
  auto randomised = MakeCcs(Everything());
  for (std::uint64_t seed = 0; seed < 50; ++seed) {
    (*plain)->Reset(seed);
    randomised->Reset(seed);
    const EnvState &p = (*plain)->state(), &r = randomised->state();
    EXPECT_EQ(p.subject, r.subject);
    EXPECT_EQ(p.tilt * 1000 + p.pan, r.tilt * 1000 + r.pan);
    EXPECT_EQ(p.cx * 1000000 + p.cy * 1000 + p.z, r.cx * 1000000 + r.cy * 1000 + r.z);
    EXPECT_EQ(p.fx, r.fx);
    EXPECT_EQ(p.fy, r.fy);
    EXPECT_EQ((*plain)->error(), randomised->error());
  }
}

// The uniform colour is (7, 7, 7) and the scene is 256 px square, so a frame corner the
// scene cannot reach in this episode is the backdrop.
bool CornerIsUniform(const CcsEnv& env) {
  const EnvState& s = env.state();
  const int x = s.offset_x > 128 ? 10 : 500, y = s.offset_y > 128 ? 10 : 500;
  for (int dy = 0; dy < 3; ++dy)
    for (int dx = 0; dx < 3; ++dx) {
      const std::uint8_t* p = Pixel(env, x + dx, y + dy);
      if (p[0] != 7 || p[1] != 7 || p[2] != 7) return false;
    }
  return true;
}

TEST(CcsScenery, BackgroundProbabilityDecidesHowManyEpisodesGetAProceduralBackdrop) {
  SceneryOptions always;
  always.background_prob = 1;
  SceneryOptions half;
  half.background_prob = 0.5f;
  SceneryOptions never;
  never.brightness = 0.001f;  // randomisation on, backdrop off
  auto a = MakeCcs(always), h = MakeCcs(half), n = MakeCcs(never);
  int textured_half = 0;
  for (std::uint64_t seed = 0; seed < 80; ++seed) {
    a->Reset(seed);
    h->Reset(seed);
    n->Reset(seed);
    EXPECT_FALSE(CornerIsUniform(*a)) << seed;
    EXPECT_TRUE(CornerIsUniform(*n)) << seed;
    textured_half += CornerIsUniform(*h) ? 0 : 1;
  }
  EXPECT_GT(textured_half, 24);  // 40 expected; binomial sd 4.5
  EXPECT_LT(textured_half, 56);
}

TEST(CcsScenery, FaceWidthScalesThePictureAboutTheFaceCentre) {
  // Scene pixel (x, y) has B = x: 40 px box to 80 px is a scale of 2, so 20 frame px right of
  // the face centre shows the scene 10 px right of it (not 20 as at the picture's scale).
  SceneryOptions o;
  o.face_width_min = o.face_width_max = 80;
  auto env = MakeCcs(o);
  for (std::uint64_t seed = 0; seed < 20; ++seed) {
    env->Reset(seed);
    const EnvState& s = env->state();
    const int fx = static_cast<int>(std::lround(s.fx)), fy = static_cast<int>(std::lround(s.fy));
    const double face_cx = s.fx - s.offset_x;  // the picture's face centre
    for (int d : {-20, 0, 20}) {
      EXPECT_NEAR(Pixel(*env, fx + d, fy)[0], face_cx + d / 2.0 + (fx - s.fx) / 2.0, 1.5) << seed << " " << d;
    }
  }
}

TEST(CcsScenery, PhotometryIsOneLookUpPerChannelOverThePapersFrame) {
  SceneryOptions o;
  o.brightness = 40;
  o.colour = 0.3f;
  o.contrast = 0.5f;
  auto plain = MakeEnv(EnvKind::kCcs, DataWithFaceBoxes());
  ASSERT_TRUE(plain.ok());
  auto* p = static_cast<CcsEnv*>(plain->get());
  auto env = MakeCcs(o);
  int changed = 0;
  for (std::uint64_t seed = 0; seed < 10; ++seed) {
    p->Reset(seed);
    env->Reset(seed);
    // The same input level maps to the same output level everywhere (a look-up table)...
    int lut[3][256];
    for (auto& c : lut) for (int& v : c) v = -1;
    for (int i = 0; i < kCcsFrameSide * kCcsFrameSide; ++i)
      for (int k = 0; k < 3; ++k) {
        const int in = p->frame_pixels()[3 * i + k], out = env->frame_pixels()[3 * i + k];
        if (lut[k][in] < 0) lut[k][in] = out;
        ASSERT_EQ(lut[k][in], out) << "seed " << seed << " channel " << k << " level " << in;
      }
    // ... which never reverses the order of levels, and moves them.
    for (int k = 0; k < 3; ++k) {
      int last = -1;
      for (int v = 0; v < 256; ++v) {
        if (lut[k][v] < 0) continue;
        EXPECT_GE(lut[k][v], last);
        last = lut[k][v];
        changed += lut[k][v] != v;
      }
    }
  }
  EXPECT_GT(changed, 1000);
}

TEST(CcsScenery, ShakeOffsetsTheViewWithinItsAmplitudeAndNeverTheState) {
  SceneryOptions o;
  o.shake_px = 4;
  auto env = MakeCcs(o, EnvKind::kCcsCont);
  auto plain = MakeEnv(EnvKind::kCcsCont, DataWithFaceBoxes());
  ASSERT_TRUE(plain.ok());
  std::vector<std::uint8_t> obs(kFrameBytes), crop(kFrameBytes);
  int shaken = 0, steps = 0;
  for (std::uint64_t seed = 0; seed < 8; ++seed) {
    env->Reset(seed);
    (*plain)->Reset(seed);
    for (int t = 0; t < 10; ++t) {
      env->Observe(obs.data(), nullptr);
      const EnvState& s = env->state();
      // The observation is the crop of the window moved by some (dx, dy) in [-4, 4]^2.
      bool found = false, centred = false;
      for (int dy = -4; dy <= 4 && !found; ++dy)
        for (int dx = -4; dx <= 4 && !found; ++dx) {
          const std::uint8_t* origin =
              env->frame_pixels() + ((s.cy + dy - s.z) * kCcsFrameSide + (s.cx + dx - s.z)) * 3;
          CcsResizer().Run(origin, kCcsFrameSide * 3, 2 * s.z, crop.data(), nullptr);
          if (crop == obs) {
            found = true;
            centred = dx == 0 && dy == 0;
          }
        }
      EXPECT_TRUE(found) << "seed " << seed << " step " << t;
      shaken += centred ? 0 : 1;
      ++steps;
      const Action a = Action::Continuous(0.5f, -0.25f, 0.1f * t - 0.5f);
      const StepResult r = env->Step(a), q = (*plain)->Step(a);
      EXPECT_EQ(r.reward, q.reward);
      EXPECT_EQ(env->state().cx, (*plain)->state().cx);
      EXPECT_EQ(env->state().cy, (*plain)->state().cy);
      EXPECT_EQ(env->state().z, (*plain)->state().z);
    }
  }
  EXPECT_GT(shaken, steps / 3);
}

TEST(CcsScenery, OutOfRangeOptionsAreRefusedNamingTheField) {
  auto refuse = [](SceneryOptions o, const std::string& field) {
    EnvOptions e;
    e.scenery = o;
    auto env = MakeEnv(EnvKind::kCcs, DataWithFaceBoxes(), e);
    ASSERT_FALSE(env.ok()) << field;
    EXPECT_NE(env.status().message().find("env.randomise." + field), std::string::npos) << env.status().message();
  };
  SceneryOptions o;
  o.background_prob = 1.5f;
  refuse(o, "background_prob");
  o = {};
  o.background_prob = std::nanf("");
  refuse(o, "background_prob");
  o = {};
  o.face_width_min = 60;
  o.face_width_max = 50;
  refuse(o, "face_width_max");
  o = {};
  o.face_width_max = 50;  // min left at 0
  refuse(o, "face_width_min");
  o = {};
  o.contrast = 1;
  refuse(o, "contrast");
  o = {};
  o.shake_px = kCcsMargin + 1;
  refuse(o, "shake_px");
}

}  // namespace
}  // namespace camrl::env
