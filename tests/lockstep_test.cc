// Multi-process test of run.lockstep: the same config run twice through `camrl run`
// (replay, learner and actor as separate processes over DDS) trains the same network.
// Without lockstep the actor and the learner interleave as the machine's load has them,
// and two runs of one config differ from the first metrics row on.
#include <gtest/gtest.h>

#include <signal.h>

#include <algorithm>
#include <fstream>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "tests/harness.h"

namespace camrl::tests {
namespace {

using std::chrono::seconds;

// metrics.csv without its timing columns (updates_per_s, wall_s), which no two runs share.
std::string MetricsWithoutTiming(const std::string& path) {
  std::istringstream in(ReadFile(path));
  std::string line, out;
  int skip_a = -1, skip_b = -1;
  bool header = true;
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    std::stringstream row(line);
    for (std::string cell; std::getline(row, cell, ',');) cells.push_back(cell);
    if (header) {
      for (int i = 0; i < static_cast<int>(cells.size()); ++i) {
        if (cells[i] == "updates_per_s") skip_a = i;
        if (cells[i] == "wall_s") skip_b = i;
      }
      header = false;
    }
    for (int i = 0; i < static_cast<int>(cells.size()); ++i) {
      if (i != skip_a && i != skip_b) out += cells[i] + ",";
    }
    out += "\n";
  }
  return out;
}

// The test config with each `from` replaced by its `to`, written into `dir`.
std::string EditedConfig(const std::string& dir, const std::vector<std::pair<std::string, std::string>>& edits) {
  std::string text = ReadFile(TestConfig("tiny_lockstep.pbtxt"));
  for (const auto& [from, to] : edits) {
    const std::size_t at = text.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    if (at != std::string::npos) text.replace(at, from.size(), to);
  }
  const std::string path = dir + "/config.pbtxt";
  std::ofstream(path) << text;
  return path;
}

std::string RunOnce(const std::string& dir, const std::string& tag, int domain,
                    const std::string& config = TestConfig("tiny_lockstep.pbtxt"), bool in_process = false) {
  const std::string exp = UniqueExperiment(tag);
  std::vector<std::string> args = {"run", "--config", config, "--domain", std::to_string(domain),
                                   "--experiment", exp, "--run-dir", dir + "/" + tag};
  if (in_process) args.push_back("--in-process");
  auto run = StartCamrl(args, dir + "/" + tag + ".log");
  EXPECT_TRUE(run->WaitFor(seconds(240))) << cli::TailOfFile(dir + "/" + tag + ".log", 20);
  EXPECT_EQ(run->exit_code(), 0) << cli::TailOfFile(dir + "/" + tag + ".log", 30)
                                 << cli::TailOfFile(dir + "/" + tag + "/logs/actor-0.log", 10);
  return MetricsWithoutTiming(dir + "/" + tag + "/metrics.csv");
}

TEST(Lockstep, TheSameConfigTrainsTheSameNetworkTwice) {
  const std::string dir = MakeTempDir("lockstep");
  const std::string first = RunOnce(dir, "first", 214);
  const std::string second = RunOnce(dir, "second", 214);
  // 300 updates in rows of 100, plus the evaluation at 150 (the one at 300 shares its
  // interval's row): the losses, mean Qs and evaluation errors of both runs, to every
  // printed digit.
  ASSERT_GE(std::count(first.begin(), first.end(), '\n'), 5) << first;
  EXPECT_EQ(first, second);
  // Update k sampled a replay of exactly min_size_to_sample + k - 1 = 99 + k transitions.
  EXPECT_NE(first.find("\n300,399,"), std::string::npos) << first;
  auto actor = ParseKeyValues(dir + "/first/logs/actor-0.log", "actor 0 final:");
  EXPECT_EQ(actor["lockstep_exits"], 0);
  // One step per update past the 100-step warm-up, and perhaps one more with the last
  // weights while the learner evaluates before it stops the run.
  EXPECT_GE(actor["env_steps"], 399);
  EXPECT_LE(actor["env_steps"], 400);
}

// The same roles as threads of one process, wired through in-process queues, train the
// same network as the processes over DDS: the same losses, mean Qs and evaluations in
// metrics.csv, and the same final table.
TEST(Lockstep, InProcessTrainsTheSameNetworkAsOverDds) {
  const std::string dir = MakeTempDir("lockstep_inproc");
  const std::string dds = RunOnce(dir, "dds", 227);
  const std::string inproc = RunOnce(dir, "inproc", 227, TestConfig("tiny_lockstep.pbtxt"), /*in_process=*/true);
  ASSERT_GE(std::count(dds.begin(), dds.end(), '\n'), 5) << dds;
  EXPECT_EQ(dds, inproc);
  // eval.md names its checkpoint's path on the first line; the table follows.
  auto table = [&](const std::string& tag) {
    const std::string text = ReadFile(dir + "/" + tag + "/eval.md");
    return text.substr(std::min(text.size(), text.find('\n')));
  };
  EXPECT_NE(table("dds").find("| Stay |"), std::string::npos) << table("dds");
  EXPECT_EQ(table("dds"), table("inproc"));
  const std::string log = ReadFile(dir + "/inproc.log");
  EXPECT_NE(log.find("in this process"), std::string::npos) << log;
  EXPECT_NE(log.find("unaccounted 0"), std::string::npos) << log;
}

// A wait that times out (here: shorter than the learner's evaluation at update 150) ends
// lock-step for the actor, which says so once; the run still finishes.
TEST(Lockstep, AWaitThatTimesOutLeavesLockstepAndTheRunFinishes) {
  const std::string dir = MakeTempDir("lockstep_timeout");
  RunOnce(dir, "run", 213, EditedConfig(dir, {{"  seed: 3\n", "  seed: 3\n  lockstep_timeout_s: 0.001\n"}}));
  const std::string log = ReadFile(dir + "/run/logs/actor-0.log");
  auto actor = ParseKeyValues(dir + "/run/logs/actor-0.log", "actor 0 final:");
  EXPECT_EQ(actor["lockstep_exits"], 1) << log;
  EXPECT_NE(log.find("leaving lock-step: this run is no longer a function of its seeds"), std::string::npos) << log;
}

// A learner killed mid-run dies with the batch the replay served it, so its restarted self
// needs one more insert than lock-step makes. The actor sees the new life in the weights'
// version and leaves lock-step at once: the run finishes without waiting out
// actor.lockstep_timeout_s (300 s here, longer than this test's limit).
TEST(Lockstep, ARestartedLearnerEndsLockstepAtOnceAndTheRunFinishes) {
  const std::string dir = MakeTempDir("lockstep_restart");
  const std::string config = EditedConfig(dir, {{"total_updates: 300\n", "total_updates: 1500\n"},
                                                {"restart_policy: \"never\"", "restart_policy: \"on-failure\""}});
  const std::string exp = UniqueExperiment("lockstep_restart");
  const std::uint32_t domain = 217;
  StatsWatch w(domain, exp);
  ASSERT_TRUE(w.ok());
  auto run = StartCamrl({"run", "--config", config, "--domain", std::to_string(domain), "--experiment", exp,
                         "--run-dir", dir + "/run"},
                        dir + "/run.log");
  ASSERT_TRUE(StatsWatch::WaitUntil([&] {
    auto l = w.Get("learner", 0);
    return !run->running() || (l && l->Get("updates") >= 500);
  }, seconds(120))) << cli::TailOfFile(dir + "/run.log", 20);
  ASSERT_TRUE(run->running()) << cli::TailOfFile(dir + "/run.log", 20);
  const int learner = ChildPid(exp, "learner");
  ASSERT_GT(learner, 0);
  ASSERT_EQ(::kill(learner, SIGKILL), 0);
  ASSERT_TRUE(run->WaitFor(seconds(200))) << cli::TailOfFile(dir + "/run.log", 20)
                                          << cli::TailOfFile(dir + "/run/logs/actor-0.log", 10);
  EXPECT_EQ(run->exit_code(), 0) << cli::TailOfFile(dir + "/run.log", 30);
  const std::string log = ReadFile(dir + "/run/logs/actor-0.log");
  EXPECT_NE(log.find("the learner restarted"), std::string::npos) << log;
  auto actor = ParseKeyValues(dir + "/run/logs/actor-0.log", "actor 0 final:");
  EXPECT_EQ(actor["lockstep_exits"], 1) << log;
  EXPECT_LT(actor["lockstep_wait_s"], 120) << "waited out a timeout";
}

}  // namespace
}  // namespace camrl::tests
