// Multi-process tests of issue 4 item 6 (e): `camrl run` leaves no process behind, whether
// it is stopped by SIGINT or ends because the learner finished.
#include <gtest/gtest.h>

#include <csignal>
#include <thread>

#include "tests/harness.h"

namespace camrl::tests {
namespace {

using std::chrono::seconds;

// No process whose command line names the experiment (every child of `camrl run` gets
// --experiment NAME) is left, allowing a moment for the kernel to finish reaping.
void ExpectNoProcessLeft(const std::string& experiment) {
  std::vector<int> left;
  StatsWatch::WaitUntil([&] {
    left = ProcessesMentioning("--experiment " + experiment);
    return left.empty();
  }, seconds(3));
  std::string pids;
  for (int p : left) pids += std::to_string(p) + " ";
  EXPECT_TRUE(left.empty()) << "processes left: " << pids;
}

TEST(CleanStop, RunForwardsSigintAndStopsEveryChild) {
  const std::string dir = MakeTempDir("stop_sigint");
  const std::string exp = UniqueExperiment("stop_sigint");
  const std::uint32_t domain = 205;
  StatsWatch w(domain, exp);
  ASSERT_TRUE(w.ok());
  auto run = StartCamrl({"run", "--config", TestConfig("tiny_dcs.pbtxt"), "--data", TinyData(),
                         "--domain", std::to_string(domain), "--experiment", exp, "--run-dir",
                         dir + "/run", "--total-updates", "1000000"},
                        dir + "/run.log");
  // Wait until every role is up and working: the learner updating, both actors stepping.
  const bool working = StatsWatch::WaitUntil([&] {
    auto l = w.Get("learner", 0);
    auto a0 = w.Get("actor", 0), a1 = w.Get("actor", 1);
    return l && l->Get("updates") > 0 && a0 && a0->Get("env_steps") > 0 && a1 && a1->Get("env_steps") > 0;
  }, seconds(90));
  ASSERT_TRUE(working) << cli::TailOfFile(dir + "/run.log", 20)
                       << cli::TailOfFile(dir + "/run/logs/learner.log", 20);
  EXPECT_GE(ProcessesMentioning("--experiment " + exp).size(), 4u);  // replay, learner, 2 actors

  ::kill(run->pid(), SIGINT);
  ASSERT_TRUE(run->WaitFor(seconds(30))) << "camrl run did not stop on SIGINT";
  EXPECT_EQ(run->exit_code(), 130) << run->DescribeExit();
  ExpectNoProcessLeft(exp);
  const std::string out = ReadFile(dir + "/run.log");
  EXPECT_NE(out.find("stopping every child"), std::string::npos) << out;
}

TEST(CleanStop, RunEndsWhenTheLearnerFinishesPrintsTheTableAndLeavesNoProcess) {
  const std::string dir = MakeTempDir("stop_done");
  const std::string exp = UniqueExperiment("stop_done");
  // No --data: the config asks for synthetic data, which `camrl run` generates into
  // <run-dir>/data (4 persons here, to stay quick).
  auto run = StartCamrl({"run", "--config", TestConfig("tiny_synth.pbtxt"), "--domain", "206",
                         "--experiment", exp, "--run-dir", dir + "/run", "--total-updates", "200"},
                        dir + "/run.log");
  ASSERT_TRUE(run->WaitFor(seconds(240))) << cli::TailOfFile(dir + "/run.log", 20);
  EXPECT_EQ(run->exit_code(), 0) << cli::TailOfFile(dir + "/run.log", 30);
  const std::string out = ReadFile(dir + "/run.log");
  EXPECT_NE(out.find("generating the synthetic data set"), std::string::npos);
  EXPECT_NE(out.find("| Stay |"), std::string::npos) << out;
  EXPECT_NE(out.find("| DDQN hint |"), std::string::npos) << out;
  ExpectNoProcessLeft(exp);
  for (const char* log : {"replay", "learner", "actor-0", "actor-1"}) {
    EXPECT_FALSE(ReadFile(dir + "/run/logs/" + std::string(log) + ".log").empty()) << log;
  }
}

}  // namespace
}  // namespace camrl::tests
