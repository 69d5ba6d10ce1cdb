#include "common/config/config.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <string>

namespace camrl::config {
namespace {

std::string SourceDir() {
  const char* s = std::getenv("CAMRL_SOURCE_DIR");
  return s ? s : ".";
}

const char* kMinimal = "name: \"t\"\ndata { synthetic: true }\n";

TEST(ConfigTest, DefaultsAreThePapers) {
  auto c = ParseConfig(kMinimal, "mem");
  ASSERT_TRUE(c.ok()) << c.status().ToString();
  EXPECT_EQ(c->replay().capacity(), 10000u);
  EXPECT_EQ(c->replay().min_size_to_sample(), 500u);
  EXPECT_FLOAT_EQ(c->replay().samples_per_insert(), 32.f);
  EXPECT_EQ(c->learner().batch(), 32u);
  EXPECT_FLOAT_EQ(c->learner().gamma(), 0.95f);
  EXPECT_FLOAT_EQ(c->learner().lr(), 1e-4f);
  EXPECT_FLOAT_EQ(c->learner().tau(), 0.001f);
  EXPECT_EQ(c->actor().epsilon_steps(), 95000u);
  EXPECT_FLOAT_EQ(c->env().e_thres(), 0.2f);
  EXPECT_FLOAT_EQ(c->env().a_p(), 0.5f);
  EXPECT_FLOAT_EQ(c->env().a_r(), 0.2f);
  EXPECT_EQ(TrainPersons(*c), (std::vector<int>{1, 2, 3, 4, 5, 6, 7, 8, 9, 10}));
  EXPECT_EQ(TestPersons(*c), (std::vector<int>{11, 12, 13, 14, 15}));
  EXPECT_EQ(NumActions(*c), 5);
}

TEST(ConfigTest, SyntaxErrorsNameFileLineAndColumn) {
  auto c = ParseConfig("name: \"t\"\nreplay {\n  capacity: -3\n}\n", "x.pbtxt");
  ASSERT_FALSE(c.ok());
  EXPECT_EQ(c.status().message().rfind("x.pbtxt:3:", 0), 0u) << c.status().message();
}

TEST(ConfigTest, UnknownFieldIsAnError) {
  auto c = ParseConfig("name: \"t\"\nlearner { batchsize: 3 }\n", "y.pbtxt");
  ASSERT_FALSE(c.ok());
  EXPECT_NE(c.status().message().find("y.pbtxt:2:"), std::string::npos) << c.status().message();
  EXPECT_NE(c.status().message().find("batchsize"), std::string::npos) << c.status().message();
}

void ExpectInvalid(const std::string& extra, const std::string& field) {
  auto c = ParseConfig(std::string(kMinimal) + extra, "z.pbtxt");
  ASSERT_FALSE(c.ok()) << extra;
  EXPECT_EQ(c.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(c.status().message().find(field), std::string::npos) << c.status().message();
}

TEST(ConfigTest, SecurityNeedsADirectoryWithGeneratedFiles) {
  ExpectInvalid("security { enabled: true }", "security.dir");
  ExpectInvalid("security { enabled: true dir: \"/nonexistent/camrl-sec\" }", "security.dir");
  EXPECT_TRUE(ParseConfig(std::string(kMinimal) + "security { enabled: false dir: \"/nonexistent\" }", "s").ok());
}

TEST(ConfigTest, RejectsUnknownEnvKind) { ExpectInvalid("env { kind: \"dsc\" }", "env.kind"); }
TEST(ConfigTest, RejectsUnknownReward) { ExpectInvalid("env { reward: \"shaped\" }", "env.reward"); }
TEST(ConfigTest, RejectsCapacityBelowMinSize) {
  ExpectInvalid("replay { capacity: 100 min_size_to_sample: 500 }", "replay.capacity");
}
TEST(ConfigTest, RejectsDeadlockingSamplesPerInsert) {
  ExpectInvalid("replay { samples_per_insert: 32 error_buffer: 100 chunk_length: 10 }", "replay.error_buffer");
}
TEST(ConfigTest, RejectsAlgorithmThatDoesNotMatchEnv) {
  ExpectInvalid("env { kind: \"dcs\" } learner { algorithm: \"ddpg\" }", "learner.algorithm");
  ExpectInvalid("env { kind: \"ccs-cont\" } learner { algorithm: \"ddqn\" }", "learner.algorithm");
}
TEST(ConfigTest, LearnerThreadsAreAutoByDefaultAndBounded) {
  EXPECT_EQ(ExperimentConfig().learner().threads(), 0u);
  ExpectInvalid("learner { threads: 257 }", "learner.threads");
}
TEST(ConfigTest, RejectsABadServicesLogPeriod) {
  ExpectInvalid("run { services_log_every_s: -1 }", "run.services_log_every_s");
  ExpectInvalid("run { services_log_every_s: nan }", "run.services_log_every_s");
  ExpectInvalid("run { services_log_every_s: 86400 }", "run.services_log_every_s");
}

TEST(ConfigTest, RejectsOverlappingSplits) {
  auto c = ParseConfig("name: \"t\"\ndata { synthetic: true train_persons: [1, 2] test_persons: [2, 3] }\n", "o");
  ASSERT_FALSE(c.ok());
  EXPECT_NE(c.status().message().find("data.test_persons"), std::string::npos) << c.status().message();
}
TEST(ConfigTest, ValPersonsAreHeldOutOfTheDefaultTrainPersons) {
  auto c = ParseConfig("name: \"t\"\ndata { synthetic: true val_persons: [3, 7] }\n", "v");
  ASSERT_TRUE(c.ok()) << c.status().ToString();
  EXPECT_EQ(ValPersons(*c), (std::vector<int>{3, 7}));
  EXPECT_EQ(TrainPersons(*c), (std::vector<int>{1, 2, 4, 5, 6, 8, 9, 10}));
  EXPECT_EQ(TestPersons(*c), (std::vector<int>{11, 12, 13, 14, 15}));
  auto plain = ParseConfig("name: \"t\"\ndata { synthetic: true }\n", "p");
  ASSERT_TRUE(plain.ok());
  EXPECT_TRUE(ValPersons(*plain).empty());
}
TEST(ConfigTest, RejectsValPersonsOverlappingTrainNamingThem) {
  auto c = ParseConfig("name: \"t\"\ndata { synthetic: true train_persons: [1, 2, 3] val_persons: [2, 3, 4] }\n",
                       "o");
  ASSERT_FALSE(c.ok());
  EXPECT_NE(c.status().message().find("data.val_persons: persons 2, 3 are also in data.train_persons"),
            std::string::npos)
      << c.status().message();
}
TEST(ConfigTest, RejectsValPersonsOverlappingTest) {
  auto c = ParseConfig("name: \"t\"\ndata { synthetic: true val_persons: [12] }\n", "o");
  ASSERT_FALSE(c.ok());
  EXPECT_NE(c.status().message().find("data.val_persons: person 12 is also in data.test_persons"), std::string::npos)
      << c.status().message();
}
TEST(ConfigTest, RejectsUnknownValPersons) {
  for (const auto& [persons, message] :
       {std::pair{"16", "data.val_persons: person 16 is outside 1..15"},
        std::pair{"0", "data.val_persons: person 0 is outside 1..15"},
        std::pair{"2, 2", "data.val_persons: person 2 is listed twice"}}) {
    auto bad = ParseConfig(std::string("name: \"t\"\ndata { synthetic: true val_persons: [") + persons + "] }\n", "u");
    ASSERT_FALSE(bad.ok()) << persons;
    EXPECT_NE(bad.status().message().find(message), std::string::npos) << bad.status().message();
  }
  auto c = ParseConfig("name: \"t\"\ndata { synthetic: true synthetic_persons: 10 val_persons: [11] test_persons: [12] }\n",
                       "g");
  ASSERT_FALSE(c.ok());
  EXPECT_NE(c.status().message().find("data.val_persons: person 11 exceeds data.synthetic_persons 10"),
            std::string::npos)
      << c.status().message();
}
TEST(ConfigTest, RejectsValPersonsThatLeaveNoTrainPersons) {
  auto c = ParseConfig("name: \"t\"\ndata { synthetic: true val_persons: [1, 2, 3, 4, 5, 6, 7, 8, 9, 10] }\n", "a");
  ASSERT_FALSE(c.ok());
  EXPECT_NE(c.status().message().find("leaves no train persons"), std::string::npos) << c.status().message();
}
TEST(ConfigTest, RejectsBadExperimentName) {
  auto c = ParseConfig("name: \"a b\"\ndata { synthetic: true }\n", "n.pbtxt");
  ASSERT_FALSE(c.ok());
  EXPECT_NE(c.status().message().find("name"), std::string::npos);
}
TEST(ConfigTest, RejectsMissingDataDir) {
  auto c = ParseConfig("name: \"t\"\n", "d.pbtxt");
  ASSERT_FALSE(c.ok());
  EXPECT_NE(c.status().message().find("data.dir"), std::string::npos);
}

TEST(ConfigTest, ReplayNeedsNoData) {
  auto c = LoadConfigUnvalidated(SourceDir() + "/deploy/configs/dcs_hint.pbtxt");
  ASSERT_TRUE(c.ok()) << c.status().ToString();
  c->mutable_data()->clear_dir();
  EXPECT_FALSE(Validate(*c).ok());
  EXPECT_TRUE(Validate(*c, /*require_data=*/false).ok());
}

TEST(ConfigTest, MissingFileIsNotFound) {
  auto c = LoadConfig("/nonexistent/c.pbtxt");
  ASSERT_FALSE(c.ok());
  EXPECT_EQ(c.status().code(), StatusCode::kNotFound);
  EXPECT_NE(c.status().message().find("/nonexistent/c.pbtxt"), std::string::npos);
}

TEST(ConfigTest, EveryShippedConfigLoads) {
  for (const char* name : {"default", "dcs_plain", "dcs_clipped", "dcs_hint", "dcs_hint_dev", "ccs_plain",
                           "ccs_clipped", "ccs_hint", "ccs_cont_hint"}) {
    const std::string path = SourceDir() + "/deploy/configs/" + name + ".pbtxt";
    auto c = LoadConfig(path);
    ASSERT_TRUE(c.ok()) << c.status().ToString();
    EXPECT_EQ(c->name(), name);
  }
  auto cont = LoadConfig(SourceDir() + "/deploy/configs/ccs_cont_hint.pbtxt");
  ASSERT_TRUE(cont.ok());
  EXPECT_EQ(cont->learner().algorithm(), "ddpg");
  EXPECT_EQ(ActionDim(*cont), 3);
  EXPECT_FLOAT_EQ(cont->learner().critic_lr(), 1e-2f);
}

TEST(ConfigTest, ImprovementsBeyondThePaperAreOffByDefault) {
  auto c = ParseConfig(kMinimal, "mem");
  ASSERT_TRUE(c.ok()) << c.status().ToString();
  EXPECT_FALSE(c->learner().dueling());
  EXPECT_FALSE(c->learner().td3());
  EXPECT_EQ(c->learner().actor_preact_penalty(), 0.f);
  EXPECT_EQ(c->learner().augment(), "");
  EXPECT_EQ(c->learner().augment_pad(), 4u);
  for (const char* name : {"dcs_hint", "ccs_hint", "ccs_cont_hint"}) {
    auto f = LoadConfig(SourceDir() + "/deploy/configs/" + name + ".pbtxt");
    ASSERT_TRUE(f.ok()) << f.status().ToString();
    EXPECT_FALSE(f->learner().dueling()) << name;
    EXPECT_EQ(f->learner().augment(), "") << name;
  }
}
TEST(ConfigTest, RejectsDuelingForDdpg) {
  ExpectInvalid("env { kind: \"ccs-cont\" } learner { algorithm: \"ddpg\" dueling: true }",
                "learner.dueling");
}
TEST(ConfigTest, RejectsTd3ForDdqnAndBadTd3Numbers) {
  ExpectInvalid("learner { td3: true }", "learner.td3");
  ExpectInvalid("env { kind: \"ccs-cont\" } learner { algorithm: \"ddpg\" td3: true td3_policy_delay: 0 }",
                "learner.td3_policy_delay");
  ExpectInvalid("env { kind: \"ccs-cont\" } learner { algorithm: \"ddpg\" td3: true td3_target_noise: -1 }",
                "learner.td3_target_noise");
  ExpectInvalid("env { kind: \"ccs-cont\" } learner { algorithm: \"ddpg\" td3: true td3_noise_clip: nan }",
                "learner.td3_noise_clip");
}
TEST(ConfigTest, RejectsThePreactPenaltyForDdqnAndBadValues) {
  ExpectInvalid("learner { actor_preact_penalty: 0.001 }", "learner.actor_preact_penalty");
  ExpectInvalid("env { kind: \"ccs-cont\" } learner { algorithm: \"ddpg\" actor_preact_penalty: -1 }",
                "learner.actor_preact_penalty");
  ExpectInvalid("env { kind: \"ccs-cont\" } learner { algorithm: \"ddpg\" actor_preact_penalty: inf }",
                "learner.actor_preact_penalty");
}
TEST(ConfigTest, ActorTrainsTrunkAndCriticStepsFirstAreOffByDefaultAndOnlyForDdpg) {
  auto c = ParseConfig(kMinimal, "mem");
  ASSERT_TRUE(c.ok()) << c.status().ToString();
  EXPECT_FALSE(c->learner().actor_trains_trunk());
  EXPECT_FALSE(c->learner().critic_steps_first());
  ExpectInvalid("learner { actor_trains_trunk: true }", "learner.actor_trains_trunk");
  ExpectInvalid("learner { critic_steps_first: true }", "learner.critic_steps_first");
  auto ddpg = ParseConfig(std::string(kMinimal) +
                              "env { kind: \"ccs-cont\" } learner { algorithm: \"ddpg\" "
                              "actor_trains_trunk: true critic_steps_first: true }",
                          "mem");
  EXPECT_TRUE(ddpg.ok()) << ddpg.status().ToString();
}
TEST(ConfigTest, CriticHalfMseIsOffByDefaultAndOnlyForDdpg) {
  auto c = ParseConfig(kMinimal, "mem");
  ASSERT_TRUE(c.ok()) << c.status().ToString();
  EXPECT_FALSE(c->learner().critic_half_mse());
  ExpectInvalid("learner { critic_half_mse: true }", "learner.critic_half_mse");
  auto ddpg = ParseConfig(std::string(kMinimal) +
                              "env { kind: \"ccs-cont\" } learner { algorithm: \"ddpg\" critic_half_mse: true }",
                          "mem");
  EXPECT_TRUE(ddpg.ok()) << ddpg.status().ToString();
}
TEST(ConfigTest, ActorWarmupIsOnlyForDdpgAndLeavesTheActorSomeUpdates) {
  auto c = ParseConfig(kMinimal, "mem");
  ASSERT_TRUE(c.ok()) << c.status().ToString();
  EXPECT_EQ(c->learner().actor_warmup_updates(), 0u);
  ExpectInvalid("learner { actor_warmup_updates: 10 }", "learner.actor_warmup_updates");
  ExpectInvalid("env { kind: \"ccs-cont\" } learner { algorithm: \"ddpg\" total_updates: 100 "
                "actor_warmup_updates: 100 }",
                "below learner.total_updates (100)");
  auto ddpg = ParseConfig(std::string(kMinimal) +
                              "env { kind: \"ccs-cont\" } learner { algorithm: \"ddpg\" total_updates: 100 "
                              "actor_warmup_updates: 99 }",
                          "mem");
  EXPECT_TRUE(ddpg.ok()) << ddpg.status().ToString();
}
TEST(ConfigTest, UnclippedNoisyActionIsOnlyForTheContinuousCcs) {
  auto c = ParseConfig(kMinimal, "mem");
  ASSERT_TRUE(c.ok()) << c.status().ToString();
  EXPECT_TRUE(c->actor().clip_noisy_action());
  ExpectInvalid("actor { clip_noisy_action: false }", "actor.clip_noisy_action");
  auto ddpg = ParseConfig(std::string(kMinimal) +
                              "env { kind: \"ccs-cont\" } learner { algorithm: \"ddpg\" } "
                              "actor { clip_noisy_action: false }",
                          "mem");
  EXPECT_TRUE(ddpg.ok()) << ddpg.status().ToString();
}
TEST(ConfigTest, ContinuousRoundingTruncatesByDefaultAndIsOnlyForTheContinuousCcs) {
  auto c = ParseConfig(kMinimal, "mem");
  ASSERT_TRUE(c.ok()) << c.status().ToString();
  EXPECT_EQ(c->env().continuous_rounding(), "truncate");
  ExpectInvalid("env { kind: \"ccs-cont\" continuous_rounding: \"floor\" } learner { algorithm: \"ddpg\" }",
                "env.continuous_rounding");
  ExpectInvalid("env { continuous_rounding: \"nearest\" }", "env.continuous_rounding");
  auto ddpg = ParseConfig(std::string(kMinimal) +
                              "env { kind: \"ccs-cont\" continuous_rounding: \"nearest\" } learner { algorithm: \"ddpg\" }",
                          "mem");
  EXPECT_TRUE(ddpg.ok()) << ddpg.status().ToString();
}
TEST(ConfigTest, FaceCentreIsBoxOrCodeAndOnlyForTheCameraSimulator) {
  auto c = ParseConfig(kMinimal, "mem");
  ASSERT_TRUE(c.ok()) << c.status().ToString();
  EXPECT_EQ(c->env().face_centre(), "box");
  ExpectInvalid("env { kind: \"ccs\" face_centre: \"round\" }", "env.face_centre");
  ExpectInvalid("env { face_centre: \"code\" }", "env.face_centre");
  EXPECT_TRUE(ParseConfig(std::string(kMinimal) + "env { kind: \"ccs\" face_centre: \"code\" }", "mem").ok());
}
TEST(ConfigTest, RandomisationIsOffByDefaultOnlyForTheCameraSimulatorAndBounded) {
  auto c = ParseConfig(kMinimal, "mem");
  ASSERT_TRUE(c.ok()) << c.status().ToString();
  EXPECT_FALSE(c->env().has_randomise());
  EXPECT_FLOAT_EQ(c->env().randomise().background_prob(), 0.f);
  EXPECT_EQ(c->env().randomise().shake_px(), 0u);
  ExpectInvalid("env { randomise { brightness: 10 } }", "env.randomise");
  ExpectInvalid("env { kind: \"ccs\" randomise { background_prob: 1.5 } }", "env.randomise.background_prob");
  ExpectInvalid("env { kind: \"ccs\" randomise { face_width_min: 80 face_width_max: 40 } }",
                "env.randomise.face_width_max");
  ExpectInvalid("env { kind: \"ccs\" randomise { face_width_max: 40 } }", "env.randomise.face_width_min");
  ExpectInvalid("env { kind: \"ccs\" randomise { contrast: 2 } }", "env.randomise.contrast");
  ExpectInvalid("env { kind: \"ccs\" randomise { shake_px: 21 } }", "env.randomise.shake_px");
  auto r = LoadConfig(SourceDir() + "/deploy/configs/ccs_cont_hint_randomise.pbtxt");
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_FLOAT_EQ(r->env().randomise().face_width_max(), 120.f);
}

TEST(ConfigTest, ApexNoiseIsOnlyForTheContinuousCcsAndSpansDownToNoiseEnd) {
  ExpectInvalid("actor { apex_noise: true }", "actor.apex_noise");
  const std::string ddpg = std::string(kMinimal) + "env { kind: \"ccs-cont\" } learner { algorithm: \"ddpg\" } ";
  auto ok = ParseConfig(ddpg + "actor { apex_noise: true } run { actors: 4 }", "mem");
  ASSERT_TRUE(ok.ok()) << ok.status().ToString();
  EXPECT_FLOAT_EQ(ok->actor().apex_noise_max(), 0.5f);
  auto zero = ParseConfig(ddpg + "actor { apex_noise: true apex_noise_max: 0 }", "mem");
  ASSERT_FALSE(zero.ok());
  EXPECT_NE(zero.status().message().find("actor.apex_noise_max"), std::string::npos) << zero.status().ToString();
  auto below = ParseConfig(ddpg + "actor { apex_noise: true apex_noise_max: 0.005 noise_end: 0.01 }", "mem");
  ASSERT_FALSE(below.ok());
  EXPECT_NE(below.status().message().find("is below actor.noise_end"), std::string::npos)
      << below.status().ToString();
}
// A lockstep config that holds, with `extra` text appended inside each section.
std::string LockstepConfig(const std::string& replay = "", const std::string& learner = "",
                           const std::string& actor = "", const std::string& run = "") {
  return "replay { chunk_length: 1 error_buffer: 32 " + replay + " } learner { requests_in_flight: 1 " + learner +
         " } actor { act_before_weights: false " + actor + " } run { lockstep: true " + run + " }";
}
TEST(ConfigTest, LockstepNamesEverySettingThatWouldLetTheSidesDrift) {
  EXPECT_FALSE(ParseConfig(kMinimal, "mem")->run().lockstep());
  auto c = ParseConfig(std::string(kMinimal) + "run { lockstep: true }", "mem");
  ASSERT_FALSE(c.ok());
  for (const char* field : {"run.lockstep", "replay.chunk_length 1 (it is 10)", "replay.error_buffer 32",
                            "learner.requests_in_flight 1 (it is 2)", "actor.act_before_weights false"}) {
    EXPECT_NE(c.status().message().find(field), std::string::npos) << field << ": " << c.status().message();
  }
  auto good = ParseConfig(std::string(kMinimal) + LockstepConfig(), "mem");
  EXPECT_TRUE(good.ok()) << good.status().ToString();
  ExpectInvalid(LockstepConfig("", "", "", "actors: 2"), "run.actors 1 (it is 2)");
  ExpectInvalid(LockstepConfig("", "", "num_envs: 4"), "actor.num_envs 1 (it is 4)");
  ExpectInvalid(LockstepConfig("samples_per_insert: 16"), "replay.samples_per_insert 32");
  ExpectInvalid(LockstepConfig("", "publish_weights_every: 5"), "learner.publish_weights_every 1 (it is 5)");
  ExpectInvalid(LockstepConfig("", "", "weights_poll_every: 3"), "actor.weights_poll_every 1 (it is 3)");
  ExpectInvalid(LockstepConfig("", "", "lockstep_timeout_s: 0"), "actor.lockstep_timeout_s");
  // Off, none of it is asked for.
  EXPECT_TRUE(ParseConfig(std::string(kMinimal) + "run { actors: 2 } replay { chunk_length: 5 }", "mem").ok());
}
TEST(ConfigTest, RejectsUnknownAugmentAndBadPad) {
  ExpectInvalid("learner { augment: \"crop\" }", "learner.augment");
  ExpectInvalid("learner { augment: \"shift\" augment_pad: 0 }", "learner.augment_pad");
  ExpectInvalid("learner { augment: \"shift\" augment_pad: 17 }", "learner.augment_pad");
}
TEST(ConfigTest, EvalEmaTauIsAFractionAndNotWithEvalTarget) {
  ExpectInvalid("learner { eval_ema_tau: -0.001 }", "learner.eval_ema_tau");
  ExpectInvalid("learner { eval_ema_tau: 1.5 }", "learner.eval_ema_tau");
  ExpectInvalid("learner { eval_ema_tau: nan }", "learner.eval_ema_tau");
  ExpectInvalid("learner { eval_ema_tau: 0.0001 eval_target: true }", "learner.eval_target");
  auto c = ParseConfig(std::string(kMinimal) + "learner { eval_ema_tau: 0.0001 }", "mem");
  ASSERT_TRUE(c.ok()) << c.status().ToString();
  EXPECT_FLOAT_EQ(c->learner().eval_ema_tau(), 1e-4f);
  EXPECT_FLOAT_EQ(ParseConfig(kMinimal, "mem")->learner().eval_ema_tau(), 0.f);
}
// deploy/run.sh's config is default.pbtxt in lock-step: the same run, the same name (and so
// the same run directory), with only the settings lock-step needs.
TEST(ConfigTest, TheMainJobIsTheDefaultRunInLockStep) {
  auto base = LoadConfig(SourceDir() + "/deploy/configs/default.pbtxt");
  auto main = LoadConfig(SourceDir() + "/deploy/configs/main.pbtxt");
  ASSERT_TRUE(base.ok()) << base.status().ToString();
  ASSERT_TRUE(main.ok()) << main.status().ToString();
  EXPECT_TRUE(main->run().lockstep());
  ExperimentConfig m = *main;
  m.mutable_run()->clear_lockstep();
  m.mutable_replay()->set_chunk_length(base->replay().chunk_length());
  m.mutable_replay()->set_error_buffer(base->replay().error_buffer());
  m.mutable_learner()->clear_requests_in_flight();
  m.mutable_actor()->clear_weights_poll_every();
  m.mutable_actor()->clear_act_before_weights();
  EXPECT_EQ(m.SerializeAsString(), base->SerializeAsString());
}
TEST(ConfigTest, ImprovementConfigsDifferFromTheFaithfulOnesOnlyInTheirOption) {
  struct Pair { const char* base; const char* variant; };
  for (Pair p : {Pair{"dcs_hint", "dcs_hint_dueling"}, Pair{"ccs_hint", "ccs_hint_dueling"},
                 Pair{"dcs_hint", "dcs_hint_augment"}, Pair{"ccs_hint", "ccs_hint_augment"}}) {
    auto base = LoadConfig(SourceDir() + "/deploy/configs/" + p.base + ".pbtxt");
    auto variant = LoadConfig(SourceDir() + "/deploy/configs/" + p.variant + ".pbtxt");
    ASSERT_TRUE(base.ok()) << base.status().ToString();
    ASSERT_TRUE(variant.ok()) << variant.status().ToString();
    EXPECT_EQ(variant->name(), p.variant);
    ExperimentConfig v = *variant;
    v.set_name(base->name());
    v.mutable_learner()->clear_dueling();
    v.mutable_learner()->clear_augment();
    v.mutable_learner()->clear_augment_pad();
    EXPECT_EQ(v.SerializeAsString(), base->SerializeAsString()) << p.variant;
    EXPECT_NE(variant->SerializeAsString(), base->SerializeAsString()) << p.variant;
  }
}

TEST(ConfigTest, TextRoundTrip) {
  auto c = ParseConfig(std::string(kMinimal) + "learner { total_updates: 77 }", "r");
  ASSERT_TRUE(c.ok());
  auto again = ParseConfig(ToText(*c), "r2");
  ASSERT_TRUE(again.ok()) << again.status().ToString();
  EXPECT_EQ(again->learner().total_updates(), 77u);
}

}  // namespace
}  // namespace camrl::config
