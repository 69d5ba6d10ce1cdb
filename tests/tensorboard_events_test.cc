// Multi-process test of what a real `camrl run` leaves for TensorBoard: the learner's events
// beside metrics.csv and the services' events under services/ (beside services.csv), read
// back down to the protobuf wire. Every CSV value must be a scalar event (zeros included:
// many service counters are 0 all run long) and no tag may have two values at one step
// (the learner's evaluations, the services recorded while the learner's count stands still).
#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <fstream>
#include <string>
#include <vector>

#include "common/tb/event_file_check.h"
#include "tests/harness.h"

namespace camrl::tests {
namespace {

using std::chrono::seconds;

TEST(TensorBoardEvents, ARunWritesEveryCsvValueAsOneScalarEventPerStep) {
  const std::string dir = MakeTempDir("tb_events");
  // tiny_lockstep (300 updates, evaluations at 150 and 300), with the services recorded
  // twice a second instead of every 10 s, so the short run has many records.
  std::string text = ReadFile(TestConfig("tiny_lockstep.pbtxt"));
  const std::string anchor = "  progress_every_s: 1\n";
  const std::size_t at = text.find(anchor);
  ASSERT_NE(at, std::string::npos);
  text.insert(at + anchor.size(), "  services_log_every_s: 0.5\n");
  const std::string config = dir + "/config.pbtxt";
  std::ofstream(config) << text;

  const std::string run_dir = dir + "/run";
  auto run = StartCamrl({"run", "--config", config, "--domain", "218", "--experiment", UniqueExperiment("tb_events"),
                         "--run-dir", run_dir},
                        dir + "/run.log");
  ASSERT_TRUE(run->WaitFor(seconds(240))) << cli::TailOfFile(dir + "/run.log", 20);
  ASSERT_EQ(run->exit_code(), 0) << cli::TailOfFile(dir + "/run.log", 30);

  // The learner: metrics.csv against the run directory's event file.
  auto metrics = tb::ExpectedFromMetricsCsv(run_dir + "/metrics.csv");
  ASSERT_TRUE(metrics.ok()) << metrics.status().ToString();
  auto learner_events = tb::ReadEventScalars(run_dir);  // fails on a value without field 2
  ASSERT_TRUE(learner_events.ok()) << learner_events.status().ToString();
  std::vector<std::string> problems = tb::CompareScalars(*metrics, *learner_events);
  EXPECT_TRUE(problems.empty()) << ::testing::PrintToString(problems);
  int losses = 0, evals = 0;
  for (const tb::ExpectedScalar& m : *metrics) {
    losses += m.tag == "train/loss";
    evals += m.tag == "eval/score";
  }
  EXPECT_EQ(losses, 4);  // 100, 150 (an evaluation), 200, 300 (an interval and an evaluation)
  EXPECT_EQ(evals, 2);

  // The services: services.csv against services/.
  auto services = tb::ExpectedFromServicesCsv(run_dir + "/services.csv");
  ASSERT_TRUE(services.ok()) << services.status().ToString();
  auto service_events = tb::ReadEventScalars(run_dir + "/services");
  ASSERT_TRUE(service_events.ok()) << service_events.status().ToString();
  problems = tb::CompareScalars(*services, *service_events);
  EXPECT_TRUE(problems.empty()) << ::testing::PrintToString(problems);
  int zeros = 0, rejected = 0;
  for (const tb::ExpectedScalar& s : *services) {
    zeros += std::strtod(s.text.c_str(), nullptr) == 0.0;
    rejected += s.tag == "replay/chunks_rejected";
  }
  EXPECT_GE(rejected, 2) << "too few records to test anything";
  EXPECT_GT(zeros, 20);
}

}  // namespace
}  // namespace camrl::tests
