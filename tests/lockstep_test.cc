// Multi-process test of run.lockstep: the same config run twice through `camrl run`
// (replay, learner and actor as separate processes over DDS) trains the same network.
// Without lockstep the actor and the learner interleave as the machine's load has them,
// and two runs of one config differ from the first metrics row on.
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <sstream>
#include <string>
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

std::string RunOnce(const std::string& dir, const std::string& tag,
                    const std::string& config = TestConfig("tiny_lockstep.pbtxt")) {
  const std::string exp = UniqueExperiment(tag);
  std::vector<std::string> args = {"run", "--config", config, "--domain", "214",
                                   "--experiment", exp, "--run-dir", dir + "/" + tag};
  auto run = StartCamrl(args, dir + "/" + tag + ".log");
  EXPECT_TRUE(run->WaitFor(seconds(240))) << cli::TailOfFile(dir + "/" + tag + ".log", 20);
  EXPECT_EQ(run->exit_code(), 0) << cli::TailOfFile(dir + "/" + tag + ".log", 30)
                                 << cli::TailOfFile(dir + "/" + tag + "/logs/actor-0.log", 10);
  return MetricsWithoutTiming(dir + "/" + tag + "/metrics.csv");
}

TEST(Lockstep, TheSameConfigTrainsTheSameNetworkTwice) {
  const std::string dir = MakeTempDir("lockstep");
  const std::string first = RunOnce(dir, "first");
  const std::string second = RunOnce(dir, "second");
  // 300 updates in rows of 100 plus two evaluations: the losses, mean Qs and evaluation
  // errors of both runs, to every printed digit.
  ASSERT_GE(std::count(first.begin(), first.end(), '\n'), 6) << first;
  EXPECT_EQ(first, second);
  // Update k sampled a replay of exactly min_size_to_sample + k - 1 = 99 + k transitions.
  EXPECT_NE(first.find("\n300,399,"), std::string::npos) << first;
  auto actor = ParseKeyValues(dir + "/first/logs/actor-0.log", "actor 0 final:");
  EXPECT_EQ(actor["lockstep_timeouts"], 0);
  // One step per update past the 100-step warm-up, and perhaps one more with the last
  // weights while the learner evaluates before it stops the run.
  EXPECT_GE(actor["env_steps"], 399);
  EXPECT_LE(actor["env_steps"], 400);
}

// A wait that times out (here: shorter than the learner's evaluation at update 150) ends
// lock-step for the actor, which says so once; the run still finishes.
TEST(Lockstep, AWaitThatTimesOutLeavesLockstepAndTheRunFinishes) {
  const std::string dir = MakeTempDir("lockstep_timeout");
  std::string text = ReadFile(TestConfig("tiny_lockstep.pbtxt"));
  const std::string seed = "  seed: 3\n";
  ASSERT_NE(text.find(seed), std::string::npos);
  text.replace(text.find(seed), seed.size(), seed + "  lockstep_timeout_s: 0.001\n");
  const std::string config = dir + "/short_timeout.pbtxt";
  std::ofstream(config) << text;
  RunOnce(dir, "run", config);
  const std::string log = ReadFile(dir + "/run/logs/actor-0.log");
  auto actor = ParseKeyValues(dir + "/run/logs/actor-0.log", "actor 0 final:");
  EXPECT_EQ(actor["lockstep_timeouts"], 1) << log;
  EXPECT_NE(log.find("leaving lock-step: this run is no longer a function of its seeds"), std::string::npos) << log;
}

}  // namespace
}  // namespace camrl::tests
