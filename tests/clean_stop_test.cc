// Multi-process tests: `camrl run` leaves no process behind, whether
// it is stopped by SIGINT or ends because the learner finished.
#include <gtest/gtest.h>

#include <csignal>
#include <filesystem>
#include <fstream>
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
  // Every service's stats were recorded over time (at least once, at the end), and the
  // replay's staging queue and the learner's final update count are among them.
  const std::string services = ReadFile(dir + "/run/services.csv");
  EXPECT_EQ(services.rfind("wall_s,role,id,key,value\n", 0), 0u) << services.substr(0, 200);
  EXPECT_NE(services.find(",replay,0,chunks_staged,"), std::string::npos);
  EXPECT_NE(services.find(",replay,0,max_staged,"), std::string::npos);
  EXPECT_NE(services.find(",learner,0,updates,200\n"), std::string::npos);
  EXPECT_NE(services.find(",actor,0,env_steps,"), std::string::npos);
  EXPECT_NE(services.find(",actor,1,env_steps,"), std::string::npos);
  EXPECT_FALSE(std::filesystem::is_empty(dir + "/run/services")) << "no TensorBoard file of the services";
}

// With run.restart_policy "on-failure" a crashed actor is started again
// (after the back-off) and the run goes on; the restarted actor gets the newest weights.
TEST(CleanStop, RunRestartsACrashedActorAndStillStopsEverything) {
  const std::string dir = MakeTempDir("restart");
  const std::string exp = UniqueExperiment("restart");
  const std::uint32_t domain = 207;
  std::string text = ReadFile(TestConfig("tiny_dcs.pbtxt"));
  const std::size_t at = text.find("run {");
  ASSERT_NE(at, std::string::npos);
  text.insert(at + 5, "\n  restart_policy: \"on-failure\"\n  restart_backoff_s: 0.5\n  max_restarts: 2");
  const std::string config = dir + "/restart.pbtxt";
  std::ofstream(config) << text;
  StatsWatch w(domain, exp);
  ASSERT_TRUE(w.ok());
  auto run = StartCamrl({"run", "--config", config, "--data", TinyData(), "--domain", std::to_string(domain),
                         "--experiment", exp, "--run-dir", dir + "/run", "--total-updates", "1000000"},
                        dir + "/run.log");
  ASSERT_TRUE(StatsWatch::WaitUntil([&] {
    auto a1 = w.Get("actor", 1);
    return a1 && a1->Get("weights_version") > 0;
  }, seconds(90))) << cli::TailOfFile(dir + "/run.log", 20);
  const auto victims = ProcessesMentioning("actor --config");
  int killed = 0;
  for (int pid : victims) {
    const std::string cmd = ReadFile("/proc/" + std::to_string(pid) + "/cmdline");
    std::string flat = cmd;
    for (char& c : flat) {
      if (c == '\0') c = ' ';
    }
    if (flat.find(exp) != std::string::npos && flat.find("--id 1 ") != std::string::npos) {
      ::kill(pid, SIGKILL);
      ++killed;
    }
  }
  ASSERT_EQ(killed, 1);
  // The restarted actor 1 starts counting its steps from zero again.
  const bool back = StatsWatch::WaitUntil([&] {
    return ReadFile(dir + "/run.log").find("restarting actor-1 (restart 1 of 2)") != std::string::npos;
  }, seconds(20));
  ASSERT_TRUE(back) << ReadFile(dir + "/run.log");
  EXPECT_TRUE(StatsWatch::WaitUntil([&] {
    const std::string log = ReadFile(dir + "/run/logs/actor-1.log");
    const std::size_t first = log.find("first weights");
    return first != std::string::npos && log.find("first weights", first + 1) != std::string::npos;
  }, seconds(30))) << ReadFile(dir + "/run/logs/actor-1.log");
  EXPECT_TRUE(run->running());
  ::kill(run->pid(), SIGTERM);
  ASSERT_TRUE(run->WaitFor(seconds(30)));
  EXPECT_EQ(run->exit_code(), 130);
  ExpectNoProcessLeft(exp);
}

}  // namespace
}  // namespace camrl::tests
