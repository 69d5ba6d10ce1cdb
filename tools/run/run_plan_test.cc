#include "tools/run/run_plan.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <fstream>

#include "tools/run/run_progress.h"

namespace camrl::cli {
namespace {

std::string WriteConfig(const std::string& text) {
  const std::string path = ::testing::TempDir() + "run_plan_test.pbtxt";
  std::ofstream(path) << text;
  return path;
}

std::string After(const std::vector<std::string>& argv, const std::string& flag) {
  auto it = std::find(argv.begin(), argv.end(), flag);
  return it == argv.end() || it + 1 == argv.end() ? "<absent>" : *(it + 1);
}

TEST(RunPlan, EveryChildGetsTheSameDomainExperimentAndConfig) {
  const std::string cfg = WriteConfig("name: \"x\" data { dir: \"/d\" } run { actors: 3 }");
  RunOverrides o;
  o.domain = 42;
  o.experiment = "exp1";
  o.total_updates = 77;
  auto plan = MakeRunPlan(cfg, o, "/bin/camrl");
  ASSERT_TRUE(plan.ok()) << plan.status().ToString();
  EXPECT_EQ(plan->actors, 3);
  EXPECT_EQ(plan->run_dir, "runs/exp1");
  std::vector<std::vector<std::string>> all = {ReplayCommand(*plan), LearnerCommand(*plan)};
  for (int i = 0; i < 3; ++i) all.push_back(ActorCommand(*plan, i));
  for (const auto& argv : all) {
    EXPECT_EQ(argv[0], "/bin/camrl");
    EXPECT_EQ(After(argv, "--domain"), "42");
    EXPECT_EQ(After(argv, "--experiment"), "exp1");
    EXPECT_EQ(After(argv, "--config"), plan->child_config_path);
  }
  EXPECT_EQ(After(all[1], "--total-updates"), "77");
  EXPECT_EQ(After(all[1], "--data"), "/d");
  EXPECT_EQ(After(all[1], "--run-dir"), "runs/exp1");
  EXPECT_EQ(After(all[4], "--id"), "2");
  EXPECT_EQ(After(all[4], "--actors"), "3");
}

TEST(RunPlan, SyntheticDataGoesIntoTheRunDirectory) {
  const std::string cfg = WriteConfig("name: \"s\" data { synthetic: true }");
  RunOverrides o;
  o.run_dir = "/tmp/r";
  auto plan = MakeRunPlan(cfg, o, "/bin/camrl");
  ASSERT_TRUE(plan.ok()) << plan.status().ToString();
  EXPECT_TRUE(plan->synthetic_data);
  EXPECT_EQ(plan->data_dir, "/tmp/r/data");
  EXPECT_EQ(plan->config.data().dir(), "/tmp/r/data");
}

TEST(RunPlan, DataFlagMakesAConfigWithoutDataUsable) {
  const std::string cfg = WriteConfig("name: \"n\"");
  EXPECT_FALSE(MakeRunPlan(cfg, RunOverrides(), "/bin/camrl").ok());
  RunOverrides o;
  o.data = "/hpid";
  auto plan = MakeRunPlan(cfg, o, "/bin/camrl");
  ASSERT_TRUE(plan.ok()) << plan.status().ToString();
  EXPECT_FALSE(plan->synthetic_data);
  EXPECT_EQ(plan->data_dir, "/hpid");
}

TEST(RunPlan, BadConfigErrorNamesTheFile) {
  const std::string cfg = WriteConfig("name: \"n\" bogus: 1");
  auto plan = MakeRunPlan(cfg, RunOverrides(), "/bin/camrl");
  ASSERT_FALSE(plan.ok());
  EXPECT_NE(plan.status().message().find(cfg), std::string::npos) << plan.status().message();
}

TEST(RunProgress, SummarizesEveryRoleAndEstimatesTheEta) {
  transport::RoleStats learner{"learner", 0, 0, {{"updates", 1000}, {"updates_per_s", 50},
                                                 {"loss", 0.5}, {"total_updates", 2000},
                                                 {"eval_update", 500}, {"eval_tilt_deg", 3},
                                                 {"eval_pan_deg", 4}}};
  transport::RoleStats replay{"replay", 0, 0, {{"transitions_inserted", 12345}}};
  transport::RoleStats a0{"actor", 0, 0, {{"env_steps", 6000}, {"episodes", 10}, {"mean_final_error", 0.2},
                                          {"epsilon", 0.5}, {"steps_per_s", 30}}};
  transport::RoleStats a1{"actor", 1, 0, {{"env_steps", 6000}, {"episodes", 10}, {"mean_final_error", 0.4},
                                          {"epsilon", 0.5}, {"steps_per_s", 20}}};
  RunProgress p = SummarizeStats({a0, a1, learner, replay}, 65, 0);
  EXPECT_EQ(p.env_steps, 12345);
  EXPECT_EQ(p.actor_steps_per_s, 50);
  EXPECT_DOUBLE_EQ(p.episode_error, 0.3);
  EXPECT_DOUBLE_EQ(p.eta_s, 20);
  EXPECT_TRUE(p.have_eval);
  const std::string line = FormatProgress(p);
  EXPECT_NE(line.find("1m05s"), std::string::npos) << line;
  EXPECT_NE(line.find("eval@500 3.0/4.0 deg"), std::string::npos) << line;
  EXPECT_NE(line.find("ETA 20s"), std::string::npos) << line;
  EXPECT_NE(line.find("eps 0.500"), std::string::npos) << line;
}

TEST(RunProgress, ShowsWhereTheCoresGoWithTheActorsSummed) {
  transport::RoleStats learner{"learner", 0, 0, {{"updates", 10}, {"cpu_percent", 180.4}}};
  transport::RoleStats replay{"replay", 0, 0, {{"transitions_inserted", 100}, {"cpu_percent", 6}}};
  transport::RoleStats a0{"actor", 0, 0, {{"env_steps", 50}, {"cpu_percent", 3}}};
  transport::RoleStats a1{"actor", 1, 0, {{"env_steps", 50}, {"cpu_percent", 2.2}}};
  RunProgress p = SummarizeStats({a0, a1, learner, replay}, 10, 100);
  EXPECT_DOUBLE_EQ(p.learner_cpu, 180.4);
  EXPECT_DOUBLE_EQ(p.actors_cpu, 5.2);
  const std::string line = FormatProgress(p);
  EXPECT_NE(line.find(" | cpu L 180% R 6% A 5% | ETA"), std::string::npos) << line;
}

TEST(RunProgress, LeavesOutTheCpuOfProcessesThatDoNotSayIt) {
  transport::RoleStats replay{"replay", 0, 0, {{"transitions_inserted", 100}, {"cpu_percent", 7}}};
  transport::RoleStats a0{"actor", 0, 0, {{"env_steps", 50}}};
  const std::string line = FormatProgress(SummarizeStats({a0, replay}, 10, 100));
  EXPECT_NE(line.find(" | cpu R 7% | ETA"), std::string::npos) << line;
  EXPECT_EQ(FormatProgress(SummarizeStats({a0}, 10, 100)).find("cpu"), std::string::npos);
}

TEST(RunProgress, FallsBackToActorStepsWithoutReplayStats) {
  transport::RoleStats a0{"actor", 0, 0, {{"env_steps", 700}}};
  RunProgress p = SummarizeStats({a0}, 1, 100);
  EXPECT_EQ(p.env_steps, 700);
  EXPECT_LT(p.eta_s, 0);
  EXPECT_NE(FormatProgress(p).find("learner starting"), std::string::npos);
}

}  // namespace
}  // namespace camrl::cli
