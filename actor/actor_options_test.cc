#include <gtest/gtest.h>

#include <string>

#include "actor/actor.h"
#include "common/config/config.h"
#include "common/env/env_config.h"

namespace camrl::actor {
namespace {

ExperimentConfig Parse(const std::string& text) {
  StatusOr<ExperimentConfig> c = config::ParseConfig("data { dir: \"in-memory\" } " + text, "test.pbtxt");
  EXPECT_TRUE(c.ok()) << c.status().ToString();
  return c.ok() ? *c : ExperimentConfig();
}

// The actor's simulators must step as the learner's evaluation does: each env.* setting
// that changes the dynamics reaches the actor's env options.
TEST(ActorOptions, EnvSettingsReachTheActorsSimulators) {
  const std::string ddpg = "learner { algorithm: \"ddpg\" } ";
  auto plain = ActorOptionsFromConfig(Parse(ddpg + "env { kind: \"ccs-cont\" }"), 0, 1, 0);
  ASSERT_TRUE(plain.ok()) << plain.status().ToString();
  EXPECT_FALSE(plain->env.round_to_nearest);
  EXPECT_FLOAT_EQ(plain->env.max_continuous_action, 1.f);

  auto nearest = ActorOptionsFromConfig(
      Parse(ddpg + "env { kind: \"ccs-cont\" continuous_rounding: \"nearest\" a_p: 0.7 } "
                   "actor { clip_noisy_action: false }"),
      0, 1, 0);
  ASSERT_TRUE(nearest.ok()) << nearest.status().ToString();
  EXPECT_TRUE(nearest->env.round_to_nearest);
  EXPECT_FLOAT_EQ(nearest->env.max_continuous_action, env::kMaxUnclippedAction);
  EXPECT_FLOAT_EQ(nearest->env.reward.a_p, 0.7f);

  auto randomised = ActorOptionsFromConfig(
      Parse(ddpg + "env { kind: \"ccs-cont\" randomise { brightness: 20 colour: 0.1 shake_px: 3 } }"), 0, 1, 0);
  ASSERT_TRUE(randomised.ok()) << randomised.status().ToString();
  EXPECT_FLOAT_EQ(randomised->env.scenery.brightness, 20.f);
  EXPECT_FLOAT_EQ(randomised->env.scenery.colour, 0.1f);
  EXPECT_EQ(randomised->env.scenery.shake_px, 3);
}

// The actor's simulator data takes env.face_centre, as the learner's evaluation data does
// (LearnerSplits.FaceCentreOfTheConfigReachesTheEvaluationData).
TEST(ActorOptions, FaceCentreReachesTheActorsSimulatorData) {
  auto box = env::EnvDataOptionsFromConfig(Parse("env { kind: \"ccs\" }"));
  ASSERT_TRUE(box.ok()) << box.status().ToString();
  EXPECT_EQ(box->face_centre, env::FaceCentre::kBox);
  EXPECT_TRUE(box->ccs);
  EXPECT_FALSE(box->dcs);
  auto code = env::EnvDataOptionsFromConfig(Parse("env { kind: \"ccs\" face_centre: \"code\" }"));
  ASSERT_TRUE(code.ok()) << code.status().ToString();
  EXPECT_EQ(code->face_centre, env::FaceCentre::kCode);
  auto dcs = env::EnvDataOptionsFromConfig(Parse(""));
  ASSERT_TRUE(dcs.ok());
  EXPECT_TRUE(dcs->dcs);
  EXPECT_FALSE(dcs->ccs);
}

}  // namespace
}  // namespace camrl::actor
